"""``_numba_speedups``: the array-operator shortcut gives numba's own answer."""

from __future__ import annotations

import operator

import pytest
from numba.core import types
from numba.core.registry import cpu_target
from numba.core.typing import npydecl

from passivewalk import _numba_speedups

ARR = types.Array(types.float64, 1, "C")
CASES = [(types.float64, types.float64), (types.int64, types.float64), (types.complex128, types.float64),
         (ARR, types.float64), (types.float64, ARR), (types.Optional(ARR), types.float64),
         (types.Optional(types.float64), types.float64), (ARR, ARR)]


def test_applied_on_import():
    assert _numba_speedups.apply()          # idempotent; model.dynamics applied it already
    assert npydecl.NumpyRulesArrayOperator.generic.__module__ == _numba_speedups.__name__


@pytest.mark.parametrize("op", [operator.mul, operator.add, operator.truediv, operator.lt])
@pytest.mark.parametrize("args", CASES)
def test_same_answer_as_the_template(op, args):
    ctx = cpu_target.typing_context
    ctx.refresh()
    template = type("T", (npydecl.NumpyRulesArrayOperator,), dict(key=op))(ctx)
    expected = _numba_speedups.original_generic(template, args, {})
    assert template.generic(args, {}) == expected
    assert (expected is None) == (not any(isinstance(a, (types.ArrayCompatible, types.Optional))
                                          and "array" in str(a) for a in args))


# Shortcut 3: numba's import-time BLAS check answered from the disk.  In a fresh
# process (the check runs once, when numba first loads its NumPy implementations).
_BLAS_PROBE = r"""
import json, sys
import numpy as np
from passivewalk.model.parameters import get_preset
from passivewalk.solvers.stepmap import Options, Walker
pre = get_preset("coleman2001")
x1 = Walker(pre.params, Options()).step(np.asarray(pre.state, float))   # loads kernels
after_step = "scipy.linalg" in sys.modules
import numba
from numba.np import arraymath, linalg
dot = numba.njit(lambda a, b: np.dot(a, b))      # a kernel that does call BLAS
a = np.arange(12.0).reshape(3, 4)
ok = bool(np.allclose(dot(a, a.T), a @ a.T))
print(json.dumps({"scipy_linalg_after_step": after_step, "have_blas": arraymath._HAVE_BLAS,
                  "step_ok": x1.status == "ok",
                  "restored": arraymath.ensure_blas is linalg.ensure_blas
                  and linalg.ensure_blas.__name__ == "ensure_blas",
                  "dot_ok": ok, "scipy_linalg_at_end": "scipy.linalg" in sys.modules}))
"""


def _probe(env_value: str) -> dict:
    import json
    import os
    import subprocess
    import sys
    env = dict(os.environ, PASSIVEWALK_NUMBA_SPEEDUPS=env_value)
    r = subprocess.run([sys.executable, "-c", _BLAS_PROBE], capture_output=True, text=True,
                       env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.splitlines()[-1])


def test_blas_probe_skips_scipy_linalg_and_keeps_blas():
    on, off = _probe("1"), _probe("0")
    # numba's own check imports scipy.linalg on the first kernel load; the probe does not
    assert off["scipy_linalg_after_step"] and not on["scipy_linalg_after_step"]
    # ... and gives the same answer, with numba's own check back in place
    assert on["have_blas"] is off["have_blas"] is True
    assert on["restored"] and off["restored"]
    # a kernel that calls BLAS still works (numba imports scipy.linalg for it)
    assert on["dot_ok"] and off["dot_ok"] and on["scipy_linalg_at_end"]
    assert on["step_ok"] and off["step_ok"]
