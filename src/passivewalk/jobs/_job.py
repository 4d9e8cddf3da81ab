"""A job: its logging, its thread count and its code fingerprint.

A *job* is a ``run_*`` function decorated with :func:`job`: it logs to the job's
log file, runs with the job's thread count, and knows the fingerprint of its own
code (:func:`job_fingerprint`: the closure of the passivewalk modules its module
imports, see :mod:`passivewalk.infra.fingerprint`).  Light on purpose (no numpy, numba
or pyarrow): the registry and a job that may not need them import only this.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import time
import warnings
from pathlib import Path
from typing import Callable, Iterator

from passivewalk import __version__
from passivewalk.infra.fingerprint import fingerprint
from passivewalk.model.errors import ParameterWarning
from passivewalk.solvers.threads import thread_count

__all__ = ["log", "REGISTRY_MODULE", "GIVEN_FINGERPRINTS", "job_fingerprint", "job_logging", "job"]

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

