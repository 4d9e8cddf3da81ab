"""Jobs of the grid fan-out: seed, spine, columns, aggregate, reproduction (the warm
cache before them: :mod:`passivewalk.jobs.warm`).

Each reads the files of the jobs before it (checked against the study's
config hash), calls :mod:`passivewalk.study.fanout` and writes its file
atomically with the provenance of :func:`passivewalk.jobs._common.study_metadata`.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from passivewalk.infra.files import atomic_write
from passivewalk.jobs._common import as_study, job, job_fingerprint, log, read_records, write_records
from passivewalk.jobs.aggregate import run_aggregate  # noqa: F401 (the grid jobs, all here)
from passivewalk.study.config import Study
from passivewalk.study.fanout import solve_columns, solve_seed, solve_spine
from passivewalk.study.rows import reproduction_rows

__all__ = ["CODE", "run_seed", "run_spine", "run_column", "run_aggregate",
           "run_reproduction"]

#: Fingerprint of this module's code (``code_hash`` of the files it writes).
CODE = job_fingerprint(__name__)


@job
def run_seed(spec: Mapping[str, Any] | Study, output: str, *, threads: int = 1) -> None:
    """Seed job: one record to ``output`` (Parquet)."""
    study = as_study(spec)
    write_records(study, [solve_seed(study)], output, "seed", CODE)


@job
def run_spine(spec: Mapping[str, Any] | Study, output: str, *, threads: int = 1) -> None:
    """Spine job: solve the seed gait (as the seed job does: the same record, so the
    spine does not wait for the seed job), continue along the first axis, write the
    spine."""
    study = as_study(spec)
    write_records(study, solve_spine(study, solve_seed(study), threads), output, "spine", CODE)


@job
def run_column(spec: Mapping[str, Any] | Study, cols: int | Sequence[int], source: str,
               output: str, *, threads: int = 1) -> None:
    """Column job: read the spine (or, without a grid, the seed), solve the grid
    columns ``cols`` (one or several), write their rows -- each with its ``col``
    -- as one part file of the hive dataset (no ``study`` column)."""
    study = as_study(spec)
    cols = [int(cols)] if isinstance(cols, int) else [int(c) for c in cols]
    if study.has_grid:
        spine = read_records(source, study, "spine")
        sources = []
        for c in cols:
            src = [r for r in spine if r["col"] == c]
            if len(src) != 1:
                raise ValueError(f"{source}: no single spine record for col {c}")
            sources.append(src[0])
    else:
        [seed_rec] = read_records(source, study, "seed")
        sources = [seed_rec]
    rows = solve_columns(study, cols, sources, threads)
    for c in cols:
        mine = [r for r in rows if r["col"] == c]
        log.info("col %d: %d rows, %d gaits, %d stable", c, len(mine),
                 sum(r["status"] == "ok" for r in mine), sum(bool(r["stable"]) for r in mine))
    write_records(study, rows, output, "column", CODE, cols=cols, partitioned=True)


@job
def run_reproduction(spec: Mapping[str, Any] | Study, aggregate: str, output: str, *,
                     threads: int = 1) -> None:
    """Reproduction job: the study's gait vs the published values, as CSV."""
    import pandas as pd             # here: the other grid jobs do without it

    study = as_study(spec)
    recs = read_records(aggregate, study, "aggregate")
    rows = reproduction_rows(study, recs[0])
    for r in rows:
        log.info("%-18s paper %.7f ours %.10f diff %+.2e (bound %.0e) %s", r["quantity"],
                 r["paper"], r["ours"], r["difference"], r["bound"], "ok" if r["ok"] else "NO")
    with atomic_write(output) as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.12g", lineterminator="\n")

