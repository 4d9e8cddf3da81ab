"""The aggregate job of a grid study: its part files into one sorted file.

Its own module, apart from :mod:`passivewalk.jobs.grid`: it imports no solver
and no compiled kernel (numba's import alone is ~0.5 s), as it only joins tables.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from passivewalk.jobs._common import as_study, checked_table, job, job_fingerprint, log, study_metadata
from passivewalk.study.aggregate import aggregate_table
from passivewalk.study.config import Study
from passivewalk.study.dataset import write_table_atomic

__all__ = ["CODE", "run_aggregate"]

#: Fingerprint of this module's code (``code_hash`` of the file it writes).
CODE = job_fingerprint(__name__)


@job
def run_aggregate(spec: Mapping[str, Any] | Study, parts: Sequence[str], output: str, *,
                  threads: int = 1) -> None:
    """Aggregate job: every part of a study into one file sorted by (col, row)."""
    study = as_study(spec)
    tables = [checked_table(p, "column", config_hash=study.config_hash) for p in parts]
    table = aggregate_table(study, tables, study_metadata(study, "aggregate", CODE))
    write_table_atomic(table, output)
    log.info("wrote %d rows to %s", table.num_rows, output)
