"""The cold-start compile helper (``solvers.compile_helper``): when it starts, and that it
is stopped and reaped.  Its effect on the cold start: ``benchmarks/cold_start.py``."""

from __future__ import annotations

import sys

import pytest

from passivewalk.solvers import compile_helper as H


@pytest.fixture
def fresh(monkeypatch):
    """The helper's per-process state reset (and restored afterwards)."""
    monkeypatch.setattr(H, "_state", {"child": None, "owner": 0, "started": False,
                                      "suspended": 0})
    monkeypatch.delenv(H.ENV_SWITCH, raising=False)
    yield
    H.stop()


def test_switch_and_suspension(fresh, monkeypatch):
    assert H.enabled()
    for off in ("0", "false", "no", "OFF"):
        monkeypatch.setenv(H.ENV_SWITCH, off)
        assert not H.enabled() and H.start() is None
    monkeypatch.setenv(H.ENV_SWITCH, "1")
    with H.suspended():
        with H.suspended():
            assert not H.enabled()
        assert not H.enabled()
        assert H.start() is None
    assert H.enabled()
    assert H._state["started"] is False and H._state["child"] is None


def test_started_once_and_a_stuck_child_is_stopped_and_reaped(fresh, monkeypatch):
    monkeypatch.setattr(H, "_command", lambda: [sys.executable, "-c", "import time; time.sleep(60)"])
    child = H.start()
    assert child is not None and child.poll() is None
    assert H.start() is None                       # once per process
    H.stop(timeout=5.0)
    assert child.returncode is not None            # terminated and reaped
    assert H._state["child"] is None


def test_the_child_runs_the_equations_group_without_a_helper_of_its_own(fresh, monkeypatch):
    seen = {}

    class Fake:
        def __init__(self, cmd, env, **kw):
            seen.update(cmd=cmd, env=env)

        def poll(self):
            return 0

    monkeypatch.setattr(H.subprocess, "Popen", Fake)
    assert H.start() is not None
    assert seen["cmd"][1:] == ["-m", "passivewalk.solvers.warmup", "equations"]
    assert seen["env"][H.ENV_SWITCH] == "0"
