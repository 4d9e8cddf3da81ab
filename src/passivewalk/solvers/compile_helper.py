"""On a cold cache, a second process compiles the generated equations while this one compiles the step kernel.

numba compiles one kernel at a time: on an empty cache the step kernel's compile
also compiles, one after the other, the large generated equations it calls.
:func:`install` registers a listener for numba's public ``numba:compile`` event
(:mod:`numba.core.event`; numba sends it when it compiles a kernel, never when it
loads one from the cache).  When the step kernel starts compiling, the listener
starts one child process, ``python -m passivewalk.solvers.warmup equations``, which
compiles those kernels (:data:`passivewalk.solvers.warmup.EQUATIONS`) into the same
cache directory, so that this process loads them when it gets there.

Nothing depends on the child: whatever it has not saved in time, this process
compiles itself.  It is started at most once per process, never while
:func:`suspended` (the warm-up's probe) and never where ``PASSIVEWALK_COMPILE_HELPER``
is "0" (or "false", "no", "off"; :func:`passivewalk.solvers.warmup.warm` sets that
for its own children).  At exit this process stops it (SIGTERM, then SIGKILL after
2 s) and reaps it.  A warm cache starts nothing.  This module imports nothing of
the package, so the step map can import it.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import subprocess
import sys
from pathlib import Path
from typing import Iterator

__all__ = ["ENV_SWITCH", "enabled", "install", "suspended", "stop"]

#: Environment variable: "0" (or "false", "no", "off") disables the helper.
ENV_SWITCH = "PASSIVEWALK_COMPILE_HELPER"
#: The kernel whose compile starts the helper: (module, qualified name).
STEP_KERNEL = ("passivewalk.solvers.stepmap", "_step_kernel")

_state: dict = {"child": None, "owner": 0, "started": False, "suspended": 0}


def enabled() -> bool:
    """Whether a cold step-kernel compile may start the helper in this process."""
    off = os.environ.get(ENV_SWITCH, "1").strip().lower() in ("0", "false", "no", "off")
    return not off and not _state["suspended"]


@contextlib.contextmanager
def suspended() -> Iterator[None]:
    """No helper starts inside this block (a probe that compiles nothing)."""
    _state["suspended"] += 1
    try:
        yield
    finally:
        _state["suspended"] -= 1


def _command() -> list[str]:
    return [sys.executable, "-m", "passivewalk.solvers.warmup", "equations"]


def start() -> subprocess.Popen | None:
    """Start the helper (once per process); None if disabled, started before, or the
    launch failed."""
    if _state["started"] or not enabled():
        return None
    _state["started"] = True
    env = dict(os.environ, **{ENV_SWITCH: "0"})
    src = str(Path(__file__).resolve().parents[2])          # this package's sources first
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    try:
        child = subprocess.Popen(_command(), env=env, stdin=subprocess.DEVNULL,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return None
    _state.update(child=child, owner=os.getpid())
    atexit.register(stop)
    return child


def stop(timeout: float = 2.0) -> None:
    """Stop the helper if it still runs (SIGTERM, then SIGKILL) and reap it."""
    child = _state["child"]
    if child is None or os.getpid() != _state["owner"]:     # none, or a forked copy
        return
    _state["child"] = None
    if child.poll() is not None:
        return
    child.terminate()
    try:
        child.wait(timeout)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()


def install() -> None:
    """Register the listener (call once, where the step kernel is defined)."""
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev):
            f = ev.data["dispatcher"].py_func
            if (f.__module__, f.__qualname__) == STEP_KERNEL:
                start()

        def on_end(self, ev):
            pass

    event.register("numba:compile", _Listener())
