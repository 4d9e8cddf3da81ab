"""The dataset IO layer: schema, null handling, atomic writes, hive reading, comparisons."""

import math
import os
import signal
import subprocess
import sys
import textwrap

import pyarrow as pa
import pyarrow.dataset as pads
import pytest

from passivewalk import PARAM_NAMES, get_preset
from passivewalk.study import dataset as D


def _record(col=0, row=0, **over):
    rec = {"study": "s", "col": col, "row": row, "status": "ok", "reason": "test",
           "stable": True, "iterations": 2, "continuation_steps": 1, "seconds": 0.1}
    rec.update(get_preset("coleman2001").params.as_dict())
    rec.update({n: 0.1 * k for k, n in enumerate(D.STATE_NAMES)})
    rec.update(period=1.0, max_abs_eigenvalue=0.8, min_clearance=0.01, min_normal_force=0.5,
               residual=1e-13)
    for k in range(D.N_EIG):
        rec[f"eig_abs_{k}"] = 0.8 - 0.1 * k
        rec[f"eig_re_{k}"] = 0.8 - 0.1 * k
        rec[f"eig_im_{k}"] = 0.0
    rec.update(over)
    return rec


def test_columns_cover_the_issue():
    names = D.column_names()
    for n in ("study", "col", "row", *PARAM_NAMES, *D.STATE_NAMES, "period",
              "max_abs_eigenvalue", "stable", "min_clearance", "min_normal_force", "status",
              "reason", "iterations", "seconds"):
        assert n in names
    for part in ("abs", "re", "im"):
        assert [f"eig_{part}_{k}" for k in range(8)] == [n for n in names
                                                          if n.startswith(f"eig_{part}_")]
    assert len(set(names)) == len(names)
    assert "study" not in D.column_names(partitioned=True)
    assert "col" in D.column_names(partitioned=True)    # a job holds several columns
    schema = D.arrow_schema()
    assert schema.field("alpha").metadata[b"unit"] == b"rad"
    assert all(f.metadata.get(b"description") for f in schema)


def test_nan_becomes_null_and_unknown_keys_fail():
    t = D.records_to_table([_record(period=float("nan"), phi=float("inf"), row=None)], {"a": 1})
    assert t.column("period").null_count == 1
    assert t.column("phi").null_count == 1
    assert t.column("row").null_count == 1
    assert D.read_metadata(t) == {"a": 1}
    with pytest.raises(KeyError, match="perod"):
        D.records_to_table([_record(perod=1.0)], None)
    with pytest.raises(ValueError, match="status"):
        D.records_to_table([_record(status=None)], None)


def test_atomic_write_roundtrip_and_stale_temp_removed(tmp_path):
    path = D.part_path(tmp_path / "dataset", "s", 3)
    assert path.as_posix().endswith("study=s/part-3.parquet")
    path.parent.mkdir(parents=True)
    stale = path.parent / ".part-3.parquet.12345.tmp"
    stale.write_bytes(b"half a file")
    t = D.records_to_table([_record(c, j) for c in (3, 7) for j in range(4)],
                           {"study": "s", "cols": [3, 7]}, partitioned=True)
    D.write_table_atomic(t, path)
    assert not stale.exists()
    back = D.read_table(path)
    assert back.equals(t)
    assert D.read_metadata(path)["cols"] == [3, 7]
    assert "study" not in back.schema.names and "col" in back.schema.names
    assert sorted(p.name for p in path.parent.iterdir()) == ["part-3.parquet"]


def test_part_path_never_float(tmp_path):
    with pytest.raises(TypeError):
        D.part_path(tmp_path, "s", 1.0)


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    path = tmp_path / "x" / "part-0.parquet"
    t = D.records_to_table([_record()], None)

    def broken(table, where, **kw):
        where.write(b"PAR1 partial")
        raise OSError("disk full")

    monkeypatch.setattr(D.pq, "write_table", broken)
    with pytest.raises(OSError, match="disk full"):
        D.write_table_atomic(t, path)
    assert list(path.parent.iterdir()) == []


def test_killed_writer_leaves_no_partial_parquet(tmp_path):
    """SIGKILL while the Parquet bytes are being written: the final path never
    exists half-written, and readers of the directory ignore the temporary file."""
    root = tmp_path / "dataset"
    path = D.part_path(root, "s", 0)
    code = textwrap.dedent(f"""
        import sys, time
        import pyarrow.parquet as pq
        from passivewalk.study import dataset as D
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_dataset import _record
        real = pq.write_table
        def slow(table, where, **kw):
            where.write(b"PAR1")
            where.flush()
            print("writing", flush=True)
            time.sleep(60)
        D.pq.write_table = slow
        t = D.records_to_table([_record(0, j) for j in range(3)], None, partitioned=True)
        D.write_table_atomic(t, {str(path)!r})
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "writing"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert not path.exists()
    leftovers = list(path.parent.iterdir())
    assert [p.name.startswith(".") and p.name.endswith(".tmp") for p in leftovers] == [True]
    # A complete sibling column is read; the hidden temporary file is ignored.
    D.write_table_atomic(D.records_to_table([_record(1, 0)], None, partitioned=True),
                         D.part_path(root, "s", 1))
    table = D.open_dataset(root).to_table()
    assert table.num_rows == 1 and table.column("col").to_pylist() == [1]
    assert pads.dataset(str(root), partitioning="hive").to_table().num_rows == 1


def test_open_dataset_partition_types(tmp_path):
    root = tmp_path / "dataset"
    for job in range(2):                   # job 0: columns 0 and 2, job 1: column 1
        recs = [_record(col, j) for col in (job, job + 2)[:2 - job] for j in range(3)]
        D.write_table_atomic(D.records_to_table(recs, {"job": job}, partitioned=True),
                             D.part_path(root, "s", job))
    t = D.open_dataset(root).to_table()
    assert t.schema.field("study").type == pa.string()
    assert t.schema.field("col").type == pa.int32()
    assert sorted(zip(t.column("col").to_pylist(), t.column("row").to_pylist())) == \
        [(i, j) for i in range(3) for j in range(3)]


def test_golden_comparison_and_csv_roundtrip(tmp_path):
    from passivewalk.study.golden import Tolerance, compare_golden
    exact = {"*": Tolerance()}
    recs = [_record(0, j, reason=f"row, {j}", period=1.0 + j / 3) for j in range(3)]
    recs[1].update(status="not_reached", stable=False, period=None)
    t = D.records_to_table(recs, None)
    csv = D.to_csv(t, tmp_path / "e.csv")
    assert "seconds" not in csv.read_text().splitlines()[0]
    back = D.read_csv(csv)
    assert compare_golden(t, back, tolerances=exact) == []          # floats round-trip exactly
    shuffled = t.take([2, 0, 1])
    assert compare_golden(shuffled, back) == []             # rows matched by keys
    near = D.records_to_table([dict(r, period=(r["period"] + 1e-12) if r["period"] else None)
                               for r in recs], None)
    assert compare_golden(near, back) == []
    far = D.records_to_table([dict(r, period=(r["period"] + 1e-6) if r["period"] else None)
                              for r in recs], None)
    diffs = compare_golden(far, back)
    assert len(diffs) == 1 and "period" in diffs[0]
    other = D.records_to_table([dict(recs[0], status="fell"), *recs[1:]], None)
    assert any("status" in d for d in compare_golden(other, back))
    slower = D.records_to_table([dict(r, seconds=99.0) for r in recs], None)
    assert D.tables_equal(slower, t)
    assert not D.tables_equal(far, t)


def test_canonical_json_and_hash_are_order_free():
    assert D.config_hash({"a": 1, "b": [1.5, 2]}) == D.config_hash({"b": [1.5, 2], "a": 1})
    assert D.config_hash({"a": 1}) != D.config_hash({"a": 2})
    with pytest.raises(ValueError):
        D.canonical_json({"a": math.nan})


def test_git_info_outside_a_repository(tmp_path):
    assert D.git_info(tmp_path) == {"git_commit": None, "git_dirty": None}
