"""Two shortcuts in numba's type inference that change no types and no machine code.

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

Both patch numba internals, so :func:`apply` checks that they are where expected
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
    """Install both shortcuts (once); True if installed."""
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
    op.generic = generic
    for name in ("code", "errmsg", "filename", "indicate", "highlight", "reset"):
        if hasattr(scheme, name):
            setattr(scheme, name, plain)
    _applied = True
    return True
