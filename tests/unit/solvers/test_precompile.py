"""The cold-start helper process (``solvers.precompile``): its plan, launch and shutdown.

No timing here (``benchmarks/cold_start.py`` measures the cold start); these check
the logic: the plan compiles exactly the signatures the step map uses, a warm cache
or the opt-out launches nothing, a failing or stuck child does not affect the
parent and is reaped, and the child fills the cache it is given.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from passivewalk import Walker, get_preset
from passivewalk.infra import cache as _cache
from passivewalk.solvers import precompile as P

SRC = str(Path(P.__file__).resolve().parents[2])


@pytest.fixture
def fresh(monkeypatch):
    """precompile's per-process state reset (and restored afterwards)."""
    monkeypatch.setattr(P, "_started", False)
    monkeypatch.setattr(P, "_child", None)
    monkeypatch.delenv(P._ENV_CHILD, raising=False)
    monkeypatch.delenv(P.ENV_OPT_OUT, raising=False)
    yield
    P.stop()


@pytest.fixture(scope="module")
def used():
    """Compile (or load) what the studies use (the warm-up job's kernels)."""
    from passivewalk.study.fanout import warm_cache
    assert warm_cache()["check"]["fixed_point"] == "ok"
    return True


def test_plan_signatures_are_the_ones_the_step_map_uses(used):
    """Each plan kernel's cache index (filled by whichever process compiled it: the
    parent or a child) holds the plan's signature and no other: a plan signature that
    differed from the parent's would show as a second entry, and so would a second
    signature compiled elsewhere (the plan must list one-signature kernels only)."""
    for module, name, args in P.PLAN + P.AFTER_STEP:
        index = P.dispatcher(module, name)._cache._cache_file._load_index()
        assert [key[0] for key in index] == [P.signature(args)], name


def test_request_only_known_kernels(fresh, monkeypatch):
    monkeypatch.setattr(P, "_requested", [])
    P.request("passivewalk.solvers.stepmap:iterate_batch")
    P.request("passivewalk.solvers.stepmap:iterate_batch")
    assert P._requested == ["passivewalk.solvers.stepmap:iterate_batch"]
    with pytest.raises(ValueError):
        P.request("passivewalk.solvers.stepmap:_step_kernel")


def test_warm_cache_launches_nothing(used, fresh, monkeypatch):
    monkeypatch.setattr(P, "_requested", [f"{m}:{n}" for m, n, _a in P.AFTER_STEP])
    assert P.missing() == []
    assert P.start() is None
    assert P._child is None


def test_opt_out(fresh, monkeypatch):
    monkeypatch.setattr(P, "missing", lambda: ["passivewalk.model.dynamics:eom"])
    for off in ("0", "false", "no", "OFF"):
        monkeypatch.setenv(P.ENV_OPT_OUT, off)
        assert not P.enabled()
        assert P.start() is None
    monkeypatch.setenv(P.ENV_OPT_OUT, "1")
    assert P.enabled()
    monkeypatch.setenv(P._ENV_CHILD, "1")       # the child itself starts none
    assert not P.enabled()


def test_failing_child_is_reaped_and_harmless(fresh, monkeypatch):
    monkeypatch.setattr(P, "missing", lambda: ["passivewalk.model.dynamics:eom"])
    monkeypatch.setattr(P, "child_command", lambda names: [sys.executable, "-c", "raise SystemExit(3)"])
    proc = P.start()
    assert proc is not None
    assert P.start() is None                    # once per process
    proc.wait(30)
    assert P.reap() == 3
    P.stop()
    assert P._child is None
    pre = get_preset("coleman2001")
    assert Walker(pre.params).step(np.array(pre.state)).status == "ok"


def test_stuck_child_is_stopped(fresh, monkeypatch):
    monkeypatch.setattr(P, "missing", lambda: ["passivewalk.model.dynamics:eom"])
    monkeypatch.setattr(P, "child_command",
                        lambda names: [sys.executable, "-c", "import time; time.sleep(60)"])
    proc = P.start()
    assert P.reap() is None
    P.stop(timeout=5.0)
    assert proc.returncode is not None          # terminated and reaped


def _child(tmp_path, parent: int, cache: str, *names: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PASSIVEWALK_CACHE_DIR=str(tmp_path), PYTHONPATH=SRC)
    env.pop(P._ENV_CHILD, None)
    return subprocess.run([sys.executable, "-m", "passivewalk.solvers.precompile", str(parent),
                           cache, *names], env=env, timeout=120, capture_output=True, text=True)


def _cache_dir(tmp_path, monkeypatch) -> str:
    monkeypatch.setenv("PASSIVEWALK_CACHE_DIR", str(tmp_path))
    return str(_cache.cache_dir())


def test_child_fills_the_cache(tmp_path, monkeypatch):
    cache = _cache_dir(tmp_path, monkeypatch)
    r = _child(tmp_path, os.getpid(), cache, "passivewalk.model.dynamics:lu_factor")
    assert r.returncode == 0, r.stderr
    assert list(Path(cache).rglob("dynamics.lu_factor-*.nbi"))
    assert list(Path(cache).rglob("dynamics.lu_factor-*.nbc"))


def test_child_stops_without_its_parent_or_with_another_cache(tmp_path, monkeypatch):
    cache = _cache_dir(tmp_path, monkeypatch)
    name = "passivewalk.model.dynamics:lu_factor"
    assert _child(tmp_path, 1, cache, name).returncode == 1           # parent gone
    assert _child(tmp_path, os.getpid(), cache + "x", name).returncode == 2
    assert not list(Path(tmp_path).rglob("*.nbi"))                  # compiled nothing


def test_wait_for_returns_when_saved_or_when_the_child_ends(fresh, monkeypatch):
    name = "passivewalk.solvers.stepmap:iterate_batch"
    monkeypatch.setattr(P, "_requested", [name])
    assert P.wait_for(name) is False                      # no child: at once
    monkeypatch.setattr(P, "missing", lambda: [name])
    monkeypatch.setattr(P, "child_command", lambda names: [sys.executable, "-c", "pass"])
    proc = P.start()
    monkeypatch.setattr(P, "_saved", lambda module, kernel: False)
    assert P.wait_for(name, timeout=30) is False          # the child ended without it
    assert proc.poll() is not None
    monkeypatch.setattr(P, "_saved", lambda module, kernel: True)
    assert P.wait_for(name) is True
    assert P.wait_for("passivewalk.model.dynamics:eom") is False     # not requested
