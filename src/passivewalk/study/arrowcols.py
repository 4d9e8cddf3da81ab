"""Arrow columns from Python values, and back to numpy, without pandas.

pyarrow imports pandas (~0.45 s) the first time ``pa.array`` (or
``ChunkedArray.to_numpy``, ``pa.scalar``, ...) meets any Python or numpy input,
to check whether it is a pandas object.  A grid job never needs pandas, so the
dataset's columns -- float64, int32, int64, bool and string, each nullable --
are built here from numpy buffers with ``pa.Array.from_buffers``, which makes no
such check.  The result equals ``pa.array(values, type=...)`` (tested).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import pyarrow as pa

__all__ = ["column_array", "repeat_string", "int_values"]

_INTS = {pa.int32(): np.int32, pa.int64(): np.int64}


def _bits(mask: np.ndarray) -> pa.Buffer:
    return pa.py_buffer(np.packbits(mask, bitorder="little"))


def column_array(values: Sequence[Any], type: pa.DataType) -> pa.Array:
    """``pa.array(values, type=type)`` for a float64, int32, int64, bool or string
    ``type`` (None: null; a float must be finite or None).  Other types: pa.array."""
    n = len(values)
    valid = np.fromiter((v is not None for v in values), dtype=bool, count=n)
    nulls = n - int(np.count_nonzero(valid))
    vbuf = _bits(valid) if nulls else None
    if pa.types.is_float64(type):
        data = np.array([0.0 if v is None else float(v) for v in values], dtype=np.float64)
        bufs = [vbuf, pa.py_buffer(data)]
    elif type in _INTS:
        data = np.array([0 if v is None else int(v) for v in values], dtype=_INTS[type])
        bufs = [vbuf, pa.py_buffer(data)]
    elif pa.types.is_boolean(type):
        data = np.fromiter((bool(v) for v in values), dtype=bool, count=n)
        bufs = [vbuf, _bits(data)]
    elif pa.types.is_string(type):
        raw = [b"" if v is None else str(v).encode("utf-8") for v in values]
        offsets = np.zeros(n + 1, dtype=np.int32)
        np.cumsum([len(b) for b in raw], out=offsets[1:])
        bufs = [vbuf, pa.py_buffer(offsets), pa.py_buffer(b"".join(raw))]
    else:
        return pa.array(values, type=type)
    return pa.Array.from_buffers(type, n, bufs, null_count=nulls)


def repeat_string(value: str, n: int) -> pa.Array:
    """A string column of ``n`` copies of ``value``."""
    return column_array([value] * n, pa.string())


def int_values(column: pa.ChunkedArray | pa.Array) -> np.ndarray:
    """The values of an int32/int64 column without nulls, as a numpy array (a copy)."""
    arr = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    if arr.null_count:
        raise ValueError("integer column with nulls")
    if arr.type not in _INTS:
        raise TypeError(f"not an int32/int64 column: {arr.type}")
    dtype = _INTS[arr.type]
    buf = arr.buffers()[1]
    if buf is None:
        return np.empty(0, dtype=dtype)
    return np.frombuffer(buf, dtype=dtype)[arr.offset:arr.offset + len(arr)].copy()
