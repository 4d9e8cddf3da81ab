"""The filled-cache marker: valid exactly while numba would use what was compiled, and
the warm_cache job that trusts it loads no kernel."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from passivewalk import _warm_marker
from passivewalk.infra import cache as _cache


def _numba_layout(cache: Path, source: Path, function: str = "f", line: int = 1,
                  data: bool = True) -> Path:
    """An index (and a data file) where numba would put them for ``source``."""
    sub = cache / _warm_marker._subdir(source)
    sub.mkdir(parents=True, exist_ok=True)
    base = f"{source.stem}.{function}-{line}.{_warm_marker._python_tag()}"
    (sub / f"{base}.nbi").write_bytes(b"index")
    if data:
        (sub / f"{base}.1.nbc").write_bytes(b"code")
    return sub / f"{base}.nbi"


@pytest.fixture()
def fake(tmp_path):
    """A package with one kernel module and one plain module, and a cache with the
    kernel's index and code where numba would put them."""
    pkg = tmp_path / "pkg"
    (pkg / "solvers").mkdir(parents=True)
    (pkg / "solvers" / "kern.py").write_text("from numba import njit\n")
    (pkg / "plain.py").write_text("x = 1\n")
    cache = tmp_path / "cache"
    _numba_layout(cache, pkg / "solvers" / "kern.py")
    # another Python's and another directory's indexes are not this package's
    other = cache / "solvers_0123"
    other.mkdir()
    (other / "kern.f-1.py39.nbi").write_bytes(b"index")
    return pkg, cache


def test_valid_after_write(fake):
    pkg, cache = fake
    path = _warm_marker.write({"check": "ok"}, cache, pkg)
    assert path.parent == cache and path.name.startswith("warm-")
    got = _warm_marker.read(cache, pkg)
    assert got == {"check": "ok", "marker": str(path)}
    m = json.loads(path.read_text())
    assert m["sources"].keys() == {"solvers/kern.py"}       # kernel sources only
    sub = _warm_marker._subdir(pkg / "solvers" / "kern.py")
    assert m["index_files"] == [f"{sub}/kern.f-1.{_warm_marker._python_tag()}.nbi"]


def test_subdirectory_named_as_numba_names_it():
    from numba.core.caching import _CacheLocator
    src = Path(_cache.__file__).parent / "solvers" / "stepmap.py"
    assert _warm_marker._subdir(src) == _CacheLocator.get_suitable_cache_subpath(str(src))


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


def test_a_lost_index_or_its_code_invalidates(fake):
    pkg, cache = fake
    _warm_marker.write({}, cache, pkg)
    code = next(cache.rglob("*.nbc"))
    code.unlink()                                   # index without code
    assert _warm_marker.read(cache, pkg) is None
    code.write_bytes(b"code")
    assert _warm_marker.read(cache, pkg) is not None
    next(cache.rglob(f"*{_warm_marker._python_tag()}.nbi")).unlink()
    assert _warm_marker.read(cache, pkg) is None


def test_no_index_of_this_package_is_not_warm(fake):
    pkg, cache = fake
    next(cache.rglob(f"*{_warm_marker._python_tag()}.nbi")).unlink()
    _warm_marker.write({}, cache, pkg)          # only the foreign index is left
    assert json.loads(_warm_marker.marker_path(cache, pkg).read_text())["index_files"] == []
    assert _warm_marker.read(cache, pkg) is None


def test_another_python_or_numba_cpu_setting_is_another_marker(fake, monkeypatch):
    pkg, cache = fake
    path = _warm_marker.write({}, cache, pkg)
    monkeypatch.setattr(_warm_marker, "_python_tag", lambda: "py399")
    assert _warm_marker.marker_path(cache, pkg) != path
    assert _warm_marker.read(cache, pkg) is None
    monkeypatch.undo()
    assert _warm_marker.read(cache, pkg) is not None
    monkeypatch.setenv("NUMBA_CPU_NAME", "generic")
    assert _warm_marker.marker_path(cache, pkg) != path
    assert _warm_marker.read(cache, pkg) is None


def test_a_symlinked_package_path_is_another_package(fake, tmp_path):
    """numba names its subdirectories by the path as imported, links not resolved."""
    pkg, cache = fake
    link = tmp_path / "link"
    link.symlink_to(pkg, target_is_directory=True)
    _warm_marker.write({}, cache, pkg)
    assert _warm_marker.marker_path(cache, link) != _warm_marker.marker_path(cache, pkg)
    assert _warm_marker.read(cache, link) is None
    _warm_marker.write({}, cache, link)         # its own indexes are not there
    assert _warm_marker.read(cache, link) is None


def test_missing_corrupt_or_foreign(fake, tmp_path):
    pkg, cache = fake
    assert _warm_marker.read(cache, pkg) is None               # none written
    path = _warm_marker.write({}, cache, pkg)
    text = path.read_text()
    path.write_text("{not json")
    assert _warm_marker.read(cache, pkg) is None
    path.write_text(text)
    # another package directory (a second clone): its marker has another name, and
    # this package's marker put there does not count for it
    other = tmp_path / "other"
    (other / "solvers").mkdir(parents=True)
    (other / "solvers" / "kern.py").write_text("from numba import njit\n")
    os.utime(other / "solvers" / "kern.py", ns=(0, (pkg / "solvers" / "kern.py").stat().st_mtime_ns))
    assert _warm_marker.marker_path(cache, other) != path
    _warm_marker.marker_path(cache, other).write_text(text)
    assert _warm_marker.read(cache, other) is None
    # a marker written on another CPU does not count here
    m = json.loads(text)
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
    """First run: loads the kernels and writes the marker.  Second: imports no numba.
    (In this session's cache: the marker is removed first and written again by the
    first run; an interrupted test only costs the next workflow one warming.)"""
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


_EXIT = r"""
import atexit, sys
from passivewalk.jobs._job import exit_process
atexit.register(lambda: open(sys.argv[1], "w").write("atexit ran"))
print("buffered line", end="")       # no newline: still in the buffer
exit_process()
print("not reached")
"""


def test_exit_process_runs_exit_handlers_flushes_and_ends(tmp_path):
    """A job's quick exit: the atexit handlers (e.g. the precompile child's reaping)
    run, buffered output arrives, status 0, and nothing after it runs."""
    flag = tmp_path / "flag"
    r = subprocess.run([sys.executable, "-c", _EXIT, str(flag)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "buffered line"
    assert flag.read_text() == "atexit ran"
