"""Arrow columns built from numpy buffers (passivewalk.study.arrowcols) equal pyarrow's own."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyarrow as pa
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from passivewalk.study.arrowcols import column_array, int_values, repeat_string

_FLOATS = st.one_of(st.none(), st.floats(allow_nan=False, allow_infinity=False))
_CASES = {
    pa.float64(): _FLOATS,
    pa.int32(): st.one_of(st.none(), st.integers(-2**31, 2**31 - 1)),
    pa.int64(): st.one_of(st.none(), st.integers(-2**63, 2**63 - 1)),
    pa.bool_(): st.one_of(st.none(), st.booleans()),
    pa.string(): st.one_of(st.none(), st.text(max_size=12)),
}


@pytest.mark.parametrize("typ", list(_CASES), ids=str)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_column_array_equals_pa_array(typ, data):
    values = data.draw(st.lists(_CASES[typ], max_size=40))
    got = column_array(values, typ)
    got.validate(full=True)
    want = pa.array(values, type=typ)
    assert got.equals(want)
    assert got.null_count == want.null_count
    assert got.to_pylist() == values


def test_helpers():
    assert repeat_string("tiny", 3).to_pylist() == ["tiny"] * 3
    assert repeat_string("x", 0).to_pylist() == []
    a = pa.chunked_array([pa.array([3, 1], pa.int32()), pa.array([2], pa.int32())])
    assert int_values(a).tolist() == [3, 1, 2]
    assert int_values(pa.array([5, 6, 7], pa.int64()).slice(1)).tolist() == [6, 7]
    with pytest.raises(ValueError, match="nulls"):
        int_values(pa.array([1, None], pa.int32()))
    with pytest.raises(TypeError):
        int_values(pa.array([1.0]))
    assert np.array_equal(int_values(pa.array([], pa.int32())), [])


def test_no_pandas_import():
    """The point of the module: building and reading a column imports no pandas."""
    code = ("import sys, pyarrow as pa\n"
            "from passivewalk.study.arrowcols import column_array, int_values\n"
            "a = column_array([1.0, None], pa.float64()); s = column_array(['a', None], pa.string())\n"
            "int_values(column_array([1, 2], pa.int32()))\n"
            "print('pandas' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
