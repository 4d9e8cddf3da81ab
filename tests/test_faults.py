"""Faults in the dataset layer and the workflow, and the safety of what is read.

- a corrupt Parquet part makes the aggregate fail with an error naming the file,
  and the previous aggregate is left untouched;
- a write error (a full disk, simulated) names the file and leaves no partial
  file, and the previous file is unchanged;
- a writer killed with SIGKILL mid-write leaves no partial Parquet file, and the
  next write of the same file succeeds;
- job order does not change the dataset: the CI study with its last column built
  first equals the committed expected results;
- configs: random keys, types and ranges fail with a message naming the key
  (hypothesis), names cannot leave results/, and nothing is eval'ed or unpickled.
"""

from __future__ import annotations

import errno
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import count_case
from passivewalk.study import dataset as D
from passivewalk.jobs import grid as JG
from passivewalk.study import config as SC
from passivewalk.study import plan as SP
from passivewalk.study import specs as SS
from passivewalk.study.schema import SCHEMA_PATH

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"


@pytest.fixture(scope="module")
def tiny_parts(tmp_path_factory):
    """The CI study's 'tiny' grid computed in-process: its parts and aggregate."""
    d = tmp_path_factory.mktemp("faults")
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    study = SP.load_studies(cfg)["tiny"]
    spec = study.to_dict()
    JG.run_seed(spec, str(d / "seed.parquet"))
    JG.run_spine(spec, str(d / "seed.parquet"), str(d / "spine.parquet"))
    parts = []
    for col in range(study.n_cols):
        out = d / "dataset" / f"study=tiny/col={col}/part-0.parquet"
        JG.run_column(spec, col, str(d / "spine.parquet"), str(out))
        parts.append(str(out))
    agg = d / "tiny.parquet"
    JG.run_aggregate(spec, parts, str(agg))
    return spec, parts, agg


def test_corrupt_part_names_the_file_and_overwrites_nothing(tiny_parts, tmp_path):
    spec, parts, agg = tiny_parts
    bad = Path(parts[1])
    good_bytes = bad.read_bytes()
    before = agg.read_bytes()
    try:
        bad.write_bytes(good_bytes[: len(good_bytes) // 2])      # truncated
        with pytest.raises(D.DatasetError, match=re.escape(str(bad))):
            JG.run_aggregate(spec, parts, str(agg))
        assert agg.read_bytes() == before
        bad.write_bytes(b"PAR1 this is not parquet PAR1")        # garbage
        with pytest.raises(D.DatasetError, match="not a readable Parquet file"):
            JG.run_aggregate(spec, parts, str(agg))
        assert agg.read_bytes() == before
        assert not [p for p in agg.parent.iterdir() if p.name.endswith(".tmp")]
    finally:
        bad.write_bytes(good_bytes)
    JG.run_aggregate(spec, parts, str(agg))
    assert D.tables_equal(pq.read_table(agg), pa.Table.from_pylist(pq.read_table(agg).to_pylist(),
                                                                  schema=pq.read_schema(agg)))


def test_disk_full_leaves_no_partial_file(tmp_path, monkeypatch):
    target = tmp_path / "out" / "part-0.parquet"
    table = pa.table({"x": list(range(1000))})
    D.write_table_atomic(table, target)
    before = target.read_bytes()

    def full_disk(tbl, fh, **kw):
        fh.write(b"PAR1" + b"\0" * 100)        # a partial write, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(D.pq, "write_table", full_disk)
    with pytest.raises(OSError) as e:
        D.write_table_atomic(pa.table({"x": [1, 2, 3]}), target)
    assert e.value.errno == errno.ENOSPC
    assert str(target) in str(e.value) and "no partial file" in str(e.value)
    assert target.read_bytes() == before
    assert sorted(p.name for p in target.parent.iterdir()) == ["part-0.parquet"]
    # a fresh file that cannot be written does not appear at all
    other = tmp_path / "out" / "part-1.parquet"
    with pytest.raises(OSError):
        D.write_table_atomic(pa.table({"x": [1]}), other)
    assert not other.exists()


def test_sigkill_mid_write_leaves_no_partial_parquet(tmp_path):
    target = tmp_path / "part-0.parquet"
    script = textwrap.dedent(f"""
        import time, pyarrow as pa, pyarrow.parquet as pq
        from passivewalk.study import dataset as D
        real = pq.write_table
        def slow(tbl, fh, **kw):
            fh.write(b"PAR1" + b"x" * 4096); fh.flush()
            print("writing", flush=True)
            time.sleep(60)
        D.pq.write_table = slow
        D.write_table_atomic(pa.table({{"x": list(range(10))}}), {str(target)!r})
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "writing"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert not target.exists()
    leftovers = list(tmp_path.iterdir())
    assert all(p.name.startswith(".") and p.name.endswith(".tmp") for p in leftovers)
    assert not list(tmp_path.glob("*.parquet"))          # invisible to readers and globs
    D.write_table_atomic(pa.table({"x": [1, 2]}), target)   # the rerun: complete file,
    assert pq.read_table(target).num_rows == 2               # stale temporary removed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["part-0.parquet"]


def _snakemake(workdir, *args):
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(workdir), *args, "--cores", "2"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_job_order_does_not_change_results(tmp_path):
    """The last column built first, on its own, then the rest: same results as the
    committed expected ones (which the default scheduling produced)."""
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(TEST_CONFIG.read_text())
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    last = SP.load_studies(cfg)["tiny"].n_cols - 1
    r = _snakemake(tmp_path, f"results/dataset/study=tiny/col={last}/part-0.parquet")
    assert r.returncode == 0, r.stderr[-2000:]
    r = _snakemake(tmp_path, "results/studies/tiny.parquet", "results/studies/paper.parquet")
    assert r.returncode == 0, r.stderr[-2000:]
    for name in ("paper", "tiny"):
        got = D.read_table(tmp_path / "results" / "studies" / f"{name}.parquet")
        problems = D.compare_tables(got, D.read_csv(ROOT / ".test" / "expected" / f"{name}.csv"))
        assert not problems, problems


# --- configs -----------------------------------------------------------------------

SCHEMA = str(SCHEMA_PATH)
BASE = yaml.safe_load(TEST_CONFIG.read_text())


def _check(cfg):
    """Validate as the workflow does: schema, then the study checks."""
    from snakemake.utils import validate
    validate(cfg, SCHEMA)
    studies = SP.load_studies(cfg)
    SS.load_basins(cfg, studies)
    SC.reproduce_studies(cfg, studies)


values = st.one_of(st.none(), st.booleans(), st.integers(-5, 50),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.lists(st.integers(), max_size=2), st.dictionaries(st.text(max_size=4),
                                                                        st.integers(), max_size=2))
paths = st.sampled_from([
    ("solver", "rtol"), ("solver", "bogus"), ("studies", "tiny", "seed", "preset"),
    ("studies", "tiny", "seed", "set"), ("studies", "tiny", "grid", 0, "count"),
    ("studies", "tiny", "grid", 0, "start"), ("studies", "tiny", "grid", 1, "param"),
    ("studies", "tiny", "grid", 1, "stop"), ("studies", "tiny", "extra"),
    ("basins", "paper_tiny", "n_steps"), ("basins", "paper_tiny", "a", "coord"),
    ("basins", "paper_tiny", "study"), ("reproduce",), ("figures",), ("unknown_top",),
])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(paths, values), min_size=1, max_size=3))
def test_random_config_edits_fail_naming_the_key(edits):
    import copy
    from snakemake.exceptions import WorkflowError
    from jsonschema import ValidationError
    count_case("config edits")
    cfg = copy.deepcopy(BASE)
    for path, value in edits:
        d = cfg
        for k in path[:-1]:
            if isinstance(d, dict):
                d = d.setdefault(k, {})
            elif isinstance(d, list) and isinstance(k, int) and k < len(d):
                d = d[k]
            else:
                d = None
                break
        if isinstance(d, dict) or (isinstance(d, list) and isinstance(path[-1], int)
                                   and path[-1] < len(d)):
            d[path[-1]] = value
    try:
        _check(cfg)
    except (WorkflowError, ValidationError, SC.StudyConfigError) as exc:
        msg = str(exc)
        assert msg.strip()
        named = {str(k) for path, _ in edits for k in path if isinstance(k, str)}
        assert any(k in msg for k in named), msg[:500]


@pytest.mark.parametrize("name", ["../evil", "/abs", "a/b", "x y", ".hidden", ""])
def test_names_cannot_leave_results(name):
    import copy
    from snakemake.exceptions import WorkflowError
    cfg = copy.deepcopy(BASE)
    cfg["studies"][name] = cfg["studies"].pop("tiny")
    with pytest.raises(WorkflowError, match="does not match"):
        _check(cfg)


def test_every_output_is_under_results_or_logs(tmp_path):
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text((ROOT / "config" / "config.yaml").read_text())
    r = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
                        "--directory", str(tmp_path), "--cores", "1", "-n", "--summary"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    outputs = [line.split("\t")[0] for line in r.stdout.splitlines()
               if "\t" in line and not line.startswith("output_file")]
    assert len(outputs) > 50
    assert all(o.startswith(("results/", "logs/")) for o in outputs), \
        [o for o in outputs if not o.startswith(("results/", "logs/"))][:5]


def test_no_eval_exec_or_pickle_of_inputs():
    sources = list((ROOT / "src" / "passivewalk").rglob("*.py")) + \
        list((ROOT / "workflow").rglob("*.py")) + list((ROOT / "workflow").rglob("*.smk")) + \
        [ROOT / "Snakefile"]
    pattern = re.compile(r"\b(eval|exec)\s*\(|\bpickle\b|yaml\.load\(|yaml\.unsafe_load|"
                         r"\bFullLoader\b|\bUnsafeLoader\b")
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in sources
            for i, line in enumerate(p.read_text().splitlines(), 1)
            if pattern.search(line) and not line.lstrip().startswith("#")]
    assert not hits, hits


def test_config_is_read_safely(tmp_path):
    from passivewalk.study.configio import ConfigFileError, load_config_yaml, merge_config
    evil = tmp_path / "evil.yaml"
    evil.write_text("__use_yte__: true\nstudies:\n  x:\n    seed:\n      preset: ?'coleman' + '2001'\n")
    with pytest.raises(ConfigFileError, match="__use_yte__"):
        load_config_yaml(evil)
    obj = tmp_path / "obj.yaml"
    obj.write_text("studies: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(ConfigFileError, match="not valid YAML"):
        load_config_yaml(obj)
    cfg = {"configfile": str(TEST_CONFIG), "figures": False}
    merge_config(cfg)
    assert cfg["figures"] is False and "tiny" in cfg["studies"] and "configfile" not in cfg
    r = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
                        "--directory", str(tmp_path), "--cores", "1", "-n",
                        "--config", f"configfile={evil}"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode != 0 and "__use_yte__" in (r.stdout + r.stderr)
    r = subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
                        "--directory", str(tmp_path), "--cores", "1", "-n",
                        "--config", f"configfile={TEST_CONFIG}"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
