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
