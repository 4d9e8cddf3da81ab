"""The workflow's first job: every compiled kernel on disk before any other job starts.

On a cold cache (or one numba would no longer use: :mod:`passivewalk._warm_marker`)
it compiles or loads every kernel the studies use
(:func:`passivewalk.study.fanout.warm_cache`) and then leaves the cache's marker.
With a valid marker it only writes its report: it imports neither numba nor the
solvers (~0.01 s in the job instead of ~0.65 s, and no numba process to end).
"""

from __future__ import annotations

import json
import time

from passivewalk import __version__, _warm_marker
from passivewalk.infra.files import write_text_atomic
from passivewalk.jobs._job import job, job_fingerprint, log

__all__ = ["CODE", "run_warm_cache"]

#: Fingerprint of this module's code (``code_hash`` of the file it writes).
CODE = job_fingerprint(__name__)


@job
def run_warm_cache(output: str, *, threads: int = 1) -> None:
    """Warm numba's cache unless its marker says it is; write a small JSON report to
    ``output`` (``compiled``: whether this job loaded the kernels; ``marker``: the
    marker file; the rest as :func:`passivewalk.study.fanout.warm_cache` reported
    when the kernels were compiled)."""
    t0 = time.perf_counter()
    found = _warm_marker.read()
    if found is not None:
        info = {**found, "compiled": False, "seconds": time.perf_counter() - t0}
        log.info("cache warm (marker %s): no kernel loaded", found["marker"])
    else:
        from passivewalk.study.fanout import warm_cache    # numba: only when needed
        warm = warm_cache()
        try:
            marker: str | None = str(_warm_marker.write(warm))
        except OSError as exc:     # a read-only or full cache: warm all the same, next time too
            log.warning("cache warm, but its marker could not be written: %s", exc)
            marker = None
        info = {**warm, "compiled": True, "marker": marker}
        log.info("cache warm: %s", info)
    info.update(package_version=__version__, code_hash=CODE)
    write_text_atomic(output, json.dumps(info, indent=2, sort_keys=True) + "\n")
