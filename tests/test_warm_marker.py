"""The filled-cache marker: valid exactly while numba would use what was compiled, and
the warm_cache job that trusts it loads no kernel."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from passivewalk import _cache, _warm_marker


@pytest.fixture()
def fake(tmp_path):
    """A package with one kernel module and one plain module, and a cache with an index."""
    pkg = tmp_path / "pkg"
    (pkg / "solvers").mkdir(parents=True)
    (pkg / "solvers" / "kern.py").write_text("from numba import njit\n")
    (pkg / "plain.py").write_text("x = 1\n")
    cache = tmp_path / "cache"
    sub = cache / "solvers_0123"
    sub.mkdir(parents=True)
    (sub / "kern.f-1.py311.nbi").write_bytes(b"index")
    return pkg, cache


def test_valid_after_write(fake):
    pkg, cache = fake
    path = _warm_marker.write({"check": "ok"}, cache, pkg)
    assert path.parent == cache and path.name.startswith("warm-")
    got = _warm_marker.read(cache, pkg)
    assert got == {"check": "ok", "marker": str(path)}
    m = json.loads(path.read_text())
    assert m["sources"].keys() == {"solvers/kern.py"}       # kernel sources only
    assert m["index_files"] == ["solvers_0123/kern.f-1.py311.nbi"]


def test_a_touched_kernel_source_invalidates(fake):
    pkg, cache = fake
    _warm_marker.write({}, cache, pkg)
    src = pkg / "solvers" / "kern.py"
    st = src.stat()
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))   # same bytes, new mtime
    assert _warm_marker.read(cache, pkg) is None


def test_other_changes(fake):
    pkg, cache = fake
    _warm_marker.write({}, cache, pkg)
    (pkg / "plain.py").write_text("x = 2\n")              # not a kernel source: still valid
    assert _warm_marker.read(cache, pkg) is not None
    (pkg / "solvers" / "more.py").write_text("import numba.njit\n")   # a new kernel source
    assert _warm_marker.read(cache, pkg) is None


def test_a_lost_index_invalidates(fake):
    pkg, cache = fake
    _warm_marker.write({}, cache, pkg)
    next(cache.rglob("*.nbi")).unlink()
    assert _warm_marker.read(cache, pkg) is None


def test_no_index_is_not_warm(fake):
    pkg, cache = fake
    next(cache.rglob("*.nbi")).unlink()
    _warm_marker.write({}, cache, pkg)
    assert _warm_marker.read(cache, pkg) is None


def test_missing_corrupt_or_foreign(fake, tmp_path):
    pkg, cache = fake
    assert _warm_marker.read(cache, pkg) is None               # none written
    path = _warm_marker.write({}, cache, pkg)
    path.write_text("{not json")
    assert _warm_marker.read(cache, pkg) is None
    # another package directory (a second clone) has a marker of its own name
    other = tmp_path / "other"
    (other / "solvers").mkdir(parents=True)
    (other / "solvers" / "kern.py").write_text("from numba import njit\n")
    _warm_marker.write({}, cache, pkg)
    assert _warm_marker.marker_path(cache, other) != _warm_marker.marker_path(cache, pkg)
    assert _warm_marker.read(cache, other) is None
    # a marker written on another CPU does not count here
    m = json.loads(path.read_text())
    m["cpu"] = "another"
    path.write_text(json.dumps(m))
    assert _warm_marker.read(cache, pkg) is None


def test_kernel_sources_are_what_the_cache_name_hashes():
    names = {f.name for f in _cache.kernel_sources()}
    assert {"dynamics.py", "stepmap.py", "_generated.py", "_dop853.py"} <= names
    assert "config.py" not in names


_JOB = r"""
import json, sys
from passivewalk.jobs.warm import run_warm_cache
run_warm_cache(sys.argv[1])
print(json.dumps({"numba": "numba" in sys.modules, "numpy": "numpy" in sys.modules}))
"""


def test_the_job_trusts_a_valid_marker_and_writes_one(tmp_path):
    """First run: loads the kernels and writes the marker.  Second: imports no numba."""
    env = dict(os.environ)
    env["PASSIVEWALK_CACHE_DIR"] = str(_cache.cache_dir().parent)    # this session's cache
    runs = []
    for k in range(2):
        out = tmp_path / f"warm{k}.json"
        if k == 0:
            _warm_marker.marker_path().unlink(missing_ok=True)
        r = subprocess.run([sys.executable, "-c", _JOB, str(out)], capture_output=True,
                           text=True, env=env, timeout=900)
        assert r.returncode == 0, r.stderr[-2000:]
        runs.append((json.loads(r.stdout.splitlines()[-1]), json.loads(out.read_text())))
    (mods0, rep0), (mods1, rep1) = runs
    assert rep0["compiled"] is True and mods0["numba"]
    assert rep1["compiled"] is False and not mods1["numba"] and not mods1["numpy"]
    assert rep1["marker"] == rep0["marker"] == str(_warm_marker.marker_path())
    assert rep1["check"] == rep0["check"] and rep0["check"]["fixed_point"] == "ok"
    assert rep1["code_hash"] == rep0["code_hash"]
    assert Path(rep1["marker"]).is_file()
