"""What every job shares: logging, threads, code fingerprints, checked reads, writes.

A *job* is a ``run_*`` function decorated with :func:`job`: it logs to the
job's log file, runs with the job's thread count, and records in each file it
writes the fingerprint of its own code (:func:`job_fingerprint`: the closure
of the passivewalk modules its module imports, see :mod:`passivewalk._fingerprint`).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import time
import warnings
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from passivewalk import __version__
from passivewalk._fingerprint import fingerprint
from passivewalk.model.parameters import ParameterWarning
from passivewalk.solvers.threads import thread_count
from passivewalk.study.config import Study
from passivewalk.study.dataset import (FORMAT_VERSION, git_info, read_metadata, read_table,
                                       records_to_table, table_from_frame, write_table_atomic)
from passivewalk.study.rows import no_gait_reason

__all__ = ["REGISTRY_MODULE", "job_fingerprint", "study_metadata", "job_logging", "job",
           "as_study", "checked_table", "read_records", "write_records", "write_frame",
           "seed_gait"]

log = logging.getLogger("passivewalk.jobs")

#: The module that wires rules to jobs: part of every job's fingerprint.
REGISTRY_MODULE = "passivewalk.jobs.registry"


#: Fingerprints handed to this process by the workflow (module -> the rule's
#: ``params: code``, computed by Snakemake from the same sources): a job process
#: then need not parse its import closure again (~0.3 s per job).
GIVEN_FINGERPRINTS: dict[str, str] = {}


def job_fingerprint(module: str) -> str:
    """Fingerprint of the code a job in ``module`` runs (with the rule wiring)."""
    return GIVEN_FINGERPRINTS.get(module) or fingerprint(module, REGISTRY_MODULE)


def study_metadata(study: Study, kind: str, code: str, cols: Sequence[int] | None = None
                   ) -> dict[str, Any]:
    """Provenance stored in each file (``code``: the job's fingerprint); no timestamps
    (reproducible content)."""
    md = {"format": "passivewalk-gaits", "format_version": FORMAT_VERSION, "kind": kind,
          "study": study.name, "config_hash": study.config_hash,
          "study_config": study.to_dict(), "tolerances": study.solver.as_dict(),
          "package_version": __version__, "code_hash": code}
    if cols is not None:
        md["cols"] = [int(c) for c in cols]
    md.update(git_info())
    return md


@contextlib.contextmanager
def job_logging(path: str | None) -> Iterator[logging.Logger]:
    """Send this process's logging (and warnings) to ``path``; log and re-raise
    any exception, so the job's log says why it failed."""
    root = logging.getLogger()
    handler: logging.Handler | None = None
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(path, mode="w")
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        root.addHandler(handler)
    old_level = root.level
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    warnings.simplefilter("ignore", ParameterWarning)
    try:
        yield log
    except BaseException:
        log.exception("job failed")
        raise
    finally:
        logging.captureWarnings(False)
        root.setLevel(old_level)
        if handler is not None:
            root.removeHandler(handler)
            handler.close()


def job(fn: Callable) -> Callable:
    """Make ``fn(*args, threads=...)`` a job: ``log_path`` and ``threads`` keywords,
    logging, the thread count of the compiled kernels."""
    @functools.wraps(fn)
    def wrapper(*args, log_path: str | None = None, threads: int = 1, **kwargs):
        with job_logging(log_path):
            t0 = time.perf_counter()
            log.info("passivewalk %s (%s), %s, threads=%d", __version__,
                     job_fingerprint(fn.__module__), fn.__name__, threads)
            with thread_count(threads):
                result = fn(*args, threads=threads, **kwargs)
            log.info("done in %.2f s", time.perf_counter() - t0)
            return result
    return wrapper


def as_study(spec: Mapping[str, Any] | Study) -> Study:
    """A study from its ``to_dict`` (as a rule passes it), or the study itself."""
    return spec if isinstance(spec, Study) else Study.from_dict(spec)


def checked_table(path: str, kind: str, **expect: Any):
    """The table in ``path``; an error unless its metadata has ``kind`` and every
    ``expect`` key with that value (e.g. ``config_hash``: the file was written for
    this configuration)."""
    table = read_table(path)
    md = read_metadata(table)
    got = {k: md.get(k) for k in ("kind", *expect)}
    if got != {"kind": kind, **expect}:
        raise ValueError(f"{path}: written for another configuration or kind "
                         f"({', '.join(f'{k} {v}' for k, v in got.items())}); rerun it")
    return table


def read_records(path: str, study: Study, kind: str) -> list[dict]:
    """The rows of a study's file of ``kind`` (checked: :func:`checked_table`)."""
    return checked_table(path, kind, config_hash=study.config_hash).to_pylist()


def write_records(study: Study, records: Sequence[Mapping], path: str, kind: str, code: str,
                  cols: Sequence[int] | None = None, partitioned: bool = False) -> None:
    """Dataset rows to ``path`` (atomically) with the study's provenance (``cols``:
    the grid columns a column job solved)."""
    table = records_to_table(records, study_metadata(study, kind, code, cols),
                             partitioned=partitioned)
    write_table_atomic(table, path)
    log.info("wrote %d rows to %s", table.num_rows, path)


def write_frame(frame, metadata: Mapping[str, Any], path: str) -> None:
    """Any DataFrame to ``path`` (atomically) with ``metadata`` as its provenance."""
    write_table_atomic(table_from_frame(frame, metadata), path)
    log.info("wrote %d rows to %s", len(frame), path)


def seed_gait(spec: Mapping[str, Any] | Study, seed: str) -> tuple[Study, dict, str | None]:
    """The study, its seed record and, if it has no gait, why (else None)."""
    study = as_study(spec)
    [rec] = read_records(seed, study, "seed")
    return study, rec, no_gait_reason(rec)
