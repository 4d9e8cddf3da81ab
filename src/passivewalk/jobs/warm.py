"""The workflow's first job: every compiled kernel on disk before any other job starts.

It runs :func:`passivewalk.solvers.warmup.warm` (what ``passivewalk warm`` runs):
a probe that loads the kernels from numba's cache and, if one is missing, the
kernel groups compiled in parallel processes (one per thread of the job, at most
one per group).  So no two later jobs compile into the cache at once.
"""

from __future__ import annotations

import json

from passivewalk import __version__
from passivewalk.infra.files import write_text_atomic
from passivewalk.jobs._job import job, job_fingerprint, log

__all__ = ["CODE", "run_warm_cache"]

#: Fingerprint of this module's code (``code_hash`` of the file it writes).
CODE = job_fingerprint(__name__)


@job
def run_warm_cache(output: str, *, threads: int = 1) -> None:
    """Warm numba's cache with ``threads`` processes; write the warm-up's report
    (:func:`passivewalk.solvers.warmup.warm`) to ``output`` as JSON.  Raises
    RuntimeError when a kernel still compiles after warming."""
    from passivewalk.solvers.warmup import warm      # numba: only when the job runs
    info = warm(processes=max(1, int(threads)))
    log.info("cache warm-up: %s", info)
    if info["status"] != "ok":
        raise RuntimeError(f"numba cache not warm: {info['reason']}")
    info.update(package_version=__version__, code_hash=CODE)
    write_text_atomic(output, json.dumps(info, indent=2, sort_keys=True) + "\n")
