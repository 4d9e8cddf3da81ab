"""Three shortcuts in numba that change no types and no machine code.

Measured on the cold start (``benchmarks/cold_start.py``, numba 0.68): typing the
generated equations spends a sixth of the compile time in two places that end in
a result numba then discards.

1. Every scalar operator (``a * b`` on floats: ~43,000 in the step map's kernels)
   is first offered to numba's NumPy array-operator template
   (``npydecl.NumpyRulesArrayOperator``), which looks up a NumPy ufunc loop for the
   operand types and only then returns None because no operand is an array.
   :func:`apply` returns None at once when no operand is an array (an ``Optional``
   stripped first, as the template does) -- the same answer, so the same template
   is chosen next.
2. numba builds an error message for every template or ``typeof`` that does not
   match (~66,000 times) and, when colorama is installed, wraps each in terminal
   style codes by initialising and de-initialising colorama around it.  The
   shortcut leaves the messages plain (``NUMBA_COLOR_SCHEME`` is "no_color" anyway:
   only a bold code and a reset are lost).

3. The first kernel a process loads or compiles makes numba import its NumPy
   implementations, and ``numba.np.arraymath`` asks at import whether a BLAS is
   there (``_HAVE_BLAS``) by importing ``scipy.linalg``: ~0.15-0.2 s of a warm
   start (measured: ``python -m cProfile -m passivewalk.cli.main fixed-point``),
   most of it scipy's array-API shim touching every lazy NumPy submodule.  No
   kernel here calls BLAS.  :func:`apply` imports ``arraymath`` with a probe that
   finds scipy's ``cython_blas`` extension on disk instead; numba's own check
   (import, LP64/ILP64 width) is put back before anything else runs, so a kernel
   that does call BLAS or LAPACK still gets it (``numba.np.linalg`` imports scipy
   then, as before).  Without the extension on disk the probe defers to numba's
   check.  Where the extension is there but scipy cannot be imported (a broken
   install), numba's own check would have said "no BLAS" and compiled
   ``np.convolve``/``np.correlate`` (its only users of the answer) without it;
   with the probe such a kernel fails to compile instead, and a BLAS integer
   width mismatch is reported when a BLAS kernel compiles, not at the first
   kernel load.  No passivewalk kernel uses either.

All patch numba internals, so :func:`apply` checks that they are where expected
and otherwise does nothing (numba then runs unchanged); ``PASSIVEWALK_NUMBA_SPEEDUPS=0``
switches them off.  Same results bit for bit: the paper's gait's step map, exact
Jacobian, fixed point and gait metrics compiled in a fresh cache with and without
them are identical (and identical to those before this module); ``tests/
test_numba_speedups.py`` checks that the shortcut gives the template's own answer.
"""

from __future__ import annotations

import os

ENV_OPT_OUT = "PASSIVEWALK_NUMBA_SPEEDUPS"
_applied = False
#: numba's own ``NumpyRulesArrayOperator.generic`` (set by :func:`apply`).
original_generic = None


def enabled() -> bool:
    return os.environ.get(ENV_OPT_OUT, "1").strip().lower() not in ("0", "false", "no", "off")


def apply() -> bool:
    """Install the shortcuts (once); True if installed."""
    global _applied, original_generic
    if _applied or not enabled():
        return _applied
    try:
        from numba.core import errors, types
        from numba.core.typing import npydecl
        op = npydecl.NumpyRulesArrayOperator
        original = op.__dict__["generic"]
        scheme = errors.termcolor()
    except Exception:          # numba's internals moved: leave numba as it is
        return False

    def generic(self, args, kws):
        if not any(isinstance(a.type if isinstance(a, types.Optional) else a, types.ArrayCompatible)
                   for a in args):
            return None
        return original(self, args, kws)

    def plain(msg):
        return msg

    original_generic = original
    _probe_blas_on_disk()
    op.generic = generic
    for name in ("code", "errmsg", "filename", "indicate", "highlight", "reset"):
        if hasattr(scheme, name):
            setattr(scheme, name, plain)
    _applied = True
    return True


def _cython_blas_on_disk() -> bool:
    """True if scipy's ``linalg/cython_blas`` extension module exists (nothing imported)."""
    import importlib.machinery
    import importlib.util
    from pathlib import Path
    try:
        spec = importlib.util.find_spec("scipy")      # a top-level find: scipy not imported
    except (ImportError, ValueError):
        return False
    if spec is None or not spec.submodule_search_locations:
        return False
    return any((Path(d) / "linalg" / f"cython_blas{suffix}").is_file()
               for d in spec.submodule_search_locations
               for suffix in importlib.machinery.EXTENSION_SUFFIXES)


def _probe_blas_on_disk() -> None:
    """Import ``numba.np.arraymath`` with its BLAS check answered from the disk
    (shortcut 3), then put numba's own ``ensure_blas`` back in both modules."""
    import sys
    if "numba.np.arraymath" in sys.modules or not _cython_blas_on_disk():
        return
    try:
        from numba.np import linalg
        original = linalg.ensure_blas
    except Exception:          # numba's internals moved: leave numba as it is
        return
    linalg.ensure_blas = lambda: None     # arraymath's import-time check only
    try:
        from numba.np import arraymath
    except Exception:          # numba's internals moved: numba imports it itself later
        return
    finally:
        linalg.ensure_blas = original
    if getattr(arraymath, "ensure_blas", original) is not original:
        arraymath.ensure_blas = original
