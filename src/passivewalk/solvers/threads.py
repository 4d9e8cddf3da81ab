"""The thread count of numba's parallel kernels, set for a block of code.

No compiled code here and no numba import at module level: a job that never
imports numba (one that only reads and writes tables) does not pay for it.
"""

from __future__ import annotations

import os
import sys

__all__ = ["thread_count", "default_threads"]


class thread_count:
    """Context manager: numba's thread count for parallel kernels (None: unchanged).

    If numba is not imported when the block starts, nothing is set: the code in
    the block has then not loaded any compiled kernel (every kernel module imports
    numba when it is imported)."""

    def __init__(self, threads: int | None):
        self.threads = threads
        self._old = None
        self._nb = None

    def __enter__(self):
        nb = sys.modules.get("numba")
        if self.threads is not None and nb is not None:
            n = max(1, min(int(self.threads), nb.config.NUMBA_NUM_THREADS))
            self._nb, self._old = nb, nb.get_num_threads()
            nb.set_num_threads(n)
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            self._nb.set_num_threads(self._old)
        return False


def default_threads() -> int:
    """Threads for the batch kernels unless a caller says: ``PASSIVEWALK_THREADS`` (1)."""
    return int(os.environ.get("PASSIVEWALK_THREADS", "1"))
