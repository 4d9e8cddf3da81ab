"""Where numba keeps the compiled kernels.

numba's own cache is keyed on each function's source file only, so editing a
module that a cached kernel calls (e.g. the generated equations) would leave
the caller's cached machine code stale.  passivewalk therefore points numba at
a directory named by a hash of the numba version and of every package module
that defines or compiles kernels (any source mentioning ``jit``; the generated
equations are compiled by ``dynamics``): any change to compiled code gives a
fresh cache, never a stale one, while edits elsewhere keep the cache.

Location: ``$PASSIVEWALK_CACHE_DIR``, else ``$NUMBA_CACHE_DIR``, else
``$XDG_CACHE_HOME/passivewalk`` (default ``~/.cache/passivewalk``), with a
``numba-<hash>`` subdirectory.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PKG = Path(__file__).resolve().parent


def source_hash() -> str:
    import numba
    h = hashlib.sha256(numba.__version__.encode())
    for f in sorted(_PKG.rglob("*.py")):
        data = f.read_bytes()
        if b"jit" in data or f.name == "_generated.py":
            h.update(f.relative_to(_PKG).as_posix().encode())
            h.update(data)
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    base = (os.environ.get("PASSIVEWALK_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
            or os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                            "passivewalk"))
    return Path(base) / f"numba-{source_hash()}"


def configure() -> Path:
    """Point numba's cache at :func:`cache_dir` (before any kernel is defined)."""
    import numba
    path = cache_dir()
    numba.config.CACHE_DIR = str(path)
    return path
