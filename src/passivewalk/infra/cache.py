"""Where numba keeps the compiled kernels.

numba's own cache is keyed on each function's source file only, so editing a
module that a cached kernel calls (e.g. the generated equations) would leave
the caller's cached machine code stale.  passivewalk therefore points numba at
a directory named by a hash of the numba version and of every package module
that defines or compiles kernels (any source mentioning ``jit``; the generated
equations are compiled by ``dynamics``): any change to compiled code gives a
fresh cache, never a stale one, while edits elsewhere keep the cache.

The hash includes the tables that kernels freeze in as constants (the generated
equations, the DOP853 tableau) and numba's optimisation level.  Unless
``NUMBA_OPT`` is set, passivewalk sets it to :data:`DEFAULT_OPT` before numba is
imported: LLVM's level 1 compiles the kernels markedly faster than numba's default
3, and the kernels run as fast (measured: ``benchmarks/cold_start.py``; the
README's timings).  Set ``NUMBA_OPT`` to choose another level.

Location: ``$PASSIVEWALK_CACHE_DIR``, else ``$NUMBA_CACHE_DIR``, else
``$XDG_CACHE_HOME/passivewalk`` (default ``~/.cache/passivewalk``), with a
``numba-<hash>`` subdirectory.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

_PKG = Path(__file__).resolve().parents[1]          # the package directory

#: numba's LLVM optimisation level unless the environment sets ``NUMBA_OPT``.
DEFAULT_OPT = 1

#: Modules whose data kernels freeze in as constants (besides those mentioning jit).
_CONSTANT_MODULES = ("_generated.py", "_dop853.py")


def numba_version() -> str:
    """numba's version, without importing numba if it is not imported yet (its import
    is ~0.5 s, which a job that only reads tables, or the workflow's Snakefile, need
    not pay)."""
    if "numba" in sys.modules:
        return sys.modules["numba"].__version__
    from importlib.metadata import version
    return version("numba")


def _numba_version_and_opt() -> tuple[str, str]:
    """numba's version and optimisation level (numba not imported for them)."""
    if "numba" in sys.modules:
        return numba_version(), str(int(sys.modules["numba"].config.OPT))
    opt = os.environ.get("NUMBA_OPT", "3")     # numba's own default
    return numba_version(), str(int(opt)) if opt.strip().isdigit() else opt.strip()


def kernel_sources(package: Path | None = None) -> list[Path]:
    """The modules the cache's name hashes, sorted: those of ``package`` (default this
    package) that define or compile kernels (any source mentioning ``jit``) and
    :data:`_CONSTANT_MODULES`."""
    return [f for f in sorted(Path(package or _PKG).rglob("*.py"))
            if f.name in _CONSTANT_MODULES or b"jit" in f.read_bytes()]


def source_hash() -> str:
    numba_version, opt = _numba_version_and_opt()
    h = hashlib.sha256(numba_version.encode())
    h.update(f"opt={opt}".encode())
    for f in kernel_sources():
        h.update(f.relative_to(_PKG).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def base_dir() -> Path:
    """The directory that holds the ``numba-<hash>`` caches (see the module's docstring)."""
    return Path(os.environ.get("PASSIVEWALK_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
                or os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                                "passivewalk"))


def cache_dir() -> Path:
    return base_dir() / f"numba-{source_hash()}"


def configure() -> Path:
    """Point numba's cache at :func:`cache_dir` (before any kernel is defined); set
    ``NUMBA_OPT`` to :data:`DEFAULT_OPT` if it is unset and numba not yet imported.

    numba is not imported here: if it is not yet, the environment tells it where
    the cache is when it is (``NUMBA_CACHE_DIR``; ``PASSIVEWALK_CACHE_DIR`` is set
    to the base directory, so that a child process computes its own
    ``numba-<hash>`` below the same base rather than below this one)."""
    if "NUMBA_OPT" not in os.environ and "numba" not in sys.modules:
        os.environ["NUMBA_OPT"] = str(DEFAULT_OPT)
    path = cache_dir()
    os.environ["PASSIVEWALK_CACHE_DIR"] = str(path.parent)
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    if "numba" in sys.modules:          # already imported: its config was read
        sys.modules["numba"].config.CACHE_DIR = str(path)
    return path
