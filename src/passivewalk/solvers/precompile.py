"""A second process that compiles independent kernels while this one compiles the step map.

numba compiles one kernel at a time, in one thread: on an empty cache the first
step map compiles some thirty kernels in a row (~30 s on one core).  Many of them
are independent of each other -- the big generated equations above all.  When
the step kernel (``stepmap._step_kernel``) starts compiling, :func:`start`
launches ``python -m passivewalk.solvers.precompile``: a child process that
compiles the kernels in :data:`PLAN` into the same content-hashed cache
directory, in about the order in which the parent will need them, so that when
the parent reaches one, numba's dispatcher finds it in the cache and loads it
instead of compiling it (the cache keeps each kernel's bitcode, so its callers
link the loaded kernel as they would a freshly compiled one: same machine code,
same results).

Nothing depends on the child: if it fails, is slow or is stopped, the parent
compiles what it does not find in the cache, as without it.

- Only on a cold cache: the child starts when the step kernel must be compiled
  (numba's ``numba:compile`` event fires on cache misses only) and some kernel
  of the plan has no cache index yet; a warm start launches nothing.
- Kernels that link the step kernel (:data:`AFTER_STEP`: the basin batch) only on
  request (:func:`request`, by the warm-up job): the child compiles them once the
  parent has saved the step kernel, and the parent :func:`wait_for` s the result
  before it calls the kernel instead of compiling it a second time.
- Opt-out: ``PASSIVEWALK_PARALLEL_COMPILE=0``.
- Lifetime: the child exits when its plan is done, when its parent has gone
  (checked before each kernel), or after :data:`TIMEOUT_S`; a parent that exits
  normally stops it (SIGTERM, then SIGKILL after 2 s) and reaps it.
- Cache writes: numba writes each index and data file to a temporary file and
  renames it (``os.replace``).  Two processes saving the *same* kernel and
  signature write equivalent files.  Two saving *different* signatures of one
  kernel at the same moment could leave index and data mismatched (numba numbers
  a data file from the index it has read), so the plan lists only kernels that
  the package compiles with one signature (``tests/unit/solvers/test_precompile.py`` checks
  that each plan kernel's cache index holds the plan's signature and no other).

Measured with ``benchmarks/cold_start.py`` (see its docstring and the README).
"""

from __future__ import annotations

import atexit
import glob
import importlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

#: Environment variable: "0" (or "false", "no", "off") disables the child.
ENV_OPT_OUT = "PASSIVEWALK_PARALLEL_COMPILE"
#: Set in the child's environment (the child starts no child).
_ENV_CHILD = "PASSIVEWALK_PRECOMPILE_CHILD"
#: The child exits after this many seconds at the latest.
TIMEOUT_S = 120

_F1, _F2, _F3, _I1 = "f8[1]", "f8[2]", "f8[3]", "i8[1]"

#: (module, kernel, argument types) in the order the child compiles them: first
#: what the parent needs soonest among the big independent kernels, then the rest of
#: the step map and the gait metrics (``GaitMetrics``).  Types: "f8[n]" a C-contiguous
#: float64 array of n dimensions, "i8[1]" one of int64, "f8" / "i8" scalars.
PLAN: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("passivewalk.model.dynamics", "contact_force", (_F1,) * 5),
    ("passivewalk.model.dynamics", "eom_derivatives", (_F1, _F1, _F1, _F2, _F1, _F3, _F2, _F2)),
    ("passivewalk.model.dynamics", "lu_factor", (_F2, _I1)),
    ("passivewalk.model.dynamics", "lu_solve", (_F2, _I1, _F1)),
    ("passivewalk.model.dynamics", "impact_pre_derivatives", (_F1, _F1, _F2, _F3)),
    ("passivewalk.model.dynamics", "impact_post_derivatives", (_F1, _F1, _F2, _F3)),
    ("passivewalk.model.dynamics", "velocities", (_F1, _F1, _F1, _F2)),
    ("passivewalk.model.dynamics", "foot_height_gradient", (_F1, _F1, _F1)),
    ("passivewalk.model.contact", "heelstrike_impulse", (_F1,) * 4),
    ("passivewalk.model.contact", "contact_ratio", (_F1, _F1)),
    ("passivewalk.solvers.metrics", "_sample",
     (_F1, _F2, _F3, "i8", "i8", _F1, _F1, _F1, _F1)),
    ("passivewalk.solvers.metrics", "_locate",
     (_F1, _F2, _F3, _F1, _F1, _F1, "i8", "f8", "f8", "i8", "i8")),
)

#: Kernels that link the step kernel: the child compiles one only when the parent asked
#: for it (:func:`request`) and only after the step kernel is in the cache (it waits).
#: The warm-up job asks for ``iterate_batch`` (the parent compiles ``step_batch`` meanwhile).
AFTER_STEP: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("passivewalk.solvers.stepmap", "iterate_batch",
     (_F2, _F1, "i8", _F1, "f8", "f8", "f8", "f8", "i8", "f8", "f8", _I1, _I1, _F1, _F2, "b1")),
)

_requested: list[str] = []
_child: subprocess.Popen | None = None
_owner = 0            # pid of the process that started the child
_started = False


def enabled() -> bool:
    """Whether a cold step-map compile may start the child (not in the child itself)."""
    if os.environ.get(_ENV_CHILD):
        return False
    return os.environ.get(ENV_OPT_OUT, "1").strip().lower() not in ("0", "false", "no", "off")


def _numba_type(spec: str):
    from numba import types
    base = {"f8": types.float64, "i8": types.int64, "b1": types.boolean}[spec[:2]]
    if spec[2:]:
        return types.Array(base, int(spec[3:-1]), "C")
    return base


def signature(args: tuple[str, ...]) -> tuple:
    """numba argument types of a :data:`PLAN` entry."""
    return tuple(_numba_type(a) for a in args)


def dispatcher(module: str, name: str):
    return getattr(importlib.import_module(module), name)


def request(*names: str) -> None:
    """Ask the child (if one starts later in this process) to compile these kernels of
    :data:`AFTER_STEP` ("module:kernel") too."""
    known = {f"{m}:{n}" for m, n, _a in AFTER_STEP}
    for n in names:
        if n not in known:
            raise ValueError(f"not in precompile.AFTER_STEP: {n}")
        if n not in _requested:
            _requested.append(n)


def _index_path(module: str, name: str) -> str:
    return dispatcher(module, name)._cache._cache_file._index_path


def _saved(module: str, name: str) -> bool:
    """Whether the kernel's cache holds an entry: numba writes the index before the data
    file (each by a rename), so both must be there."""
    index = _index_path(module, name)
    return os.path.exists(index) and bool(glob.glob(glob.escape(index[:-len(".nbi")]) + ".*.nbc"))


def wait_for(name: str, timeout: float = 60.0) -> bool:
    """Block until the child has saved the requested kernel ``name`` ("module:kernel"),
    has exited, or ``timeout`` s have passed; True if saved.  Returns at once when no
    child of this process was asked for it.  For a caller about to call a kernel that
    the child is compiling: loading it is cheaper than compiling it once more."""
    if _child is None or os.getpid() != _owner or name not in _requested:
        return False
    module, kernel = name.split(":")
    deadline = time.monotonic() + timeout
    while not _saved(module, kernel):
        if _child.poll() is not None or time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def missing() -> list[str]:
    """Names ("module:kernel") of the plan's kernels (and of the requested
    :data:`AFTER_STEP` ones) without a cache index yet."""
    out = []
    after = [e for e in AFTER_STEP if f"{e[0]}:{e[1]}" in _requested]
    for module, name, _args in PLAN + tuple(after):
        try:
            present = os.path.exists(_index_path(module, name))
        except Exception:          # numba internals moved: treat as missing
            present = False
        if not present:
            out.append(f"{module}:{name}")
    return out


def child_command(names: list[str]) -> list[str]:
    """The child's command line: parent pid, the cache directory numba uses here, then
    the kernels."""
    import numba
    return [sys.executable, "-m", "passivewalk.solvers.precompile", str(os.getpid()),
            str(numba.config.CACHE_DIR), *names]


def start() -> subprocess.Popen | None:
    """Launch the child (once per process) for the plan's missing kernels; returns it,
    or None when disabled, already started, nothing is missing or the launch failed."""
    global _child, _owner, _started
    if _started or not enabled():
        return None
    _started = True
    names = missing()
    if not names:
        return None
    env = dict(os.environ)
    env[_ENV_CHILD] = "1"
    src = str(Path(__file__).resolve().parents[2])          # the package's own sources
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    try:
        _child = subprocess.Popen(child_command(names), env=env, stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  close_fds=True)
    except OSError:
        _child = None
        return None
    _owner = os.getpid()
    atexit.register(stop)
    return _child


def reap() -> int | None:
    """Collect the child if it has exited; its return code (None while it runs)."""
    return None if _child is None or os.getpid() != _owner else _child.poll()


def stop(timeout: float = 2.0) -> None:
    """Stop the child if it still runs (SIGTERM, then SIGKILL) and reap it."""
    global _child
    if os.getpid() != _owner:           # a forked copy of the parent: not its child
        return
    proc, _child = _child, None
    if proc is None or proc.poll() is not None:
        return
    try:
        proc.terminate()
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    except OSError:
        pass


def install(step_kernel) -> None:
    """Start the child when ``step_kernel`` starts compiling (a cache miss), and reap
    it when that compile ends.  Costs nothing on a warm cache (no compile event)."""
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev):
            if ev.data["dispatcher"] is step_kernel:
                start()

        def on_end(self, ev):
            if ev.data["dispatcher"] is step_kernel:
                reap()

    if enabled():
        event.register("numba:compile", _Listener())


def _exit_on_signal(signum, frame):
    raise SystemExit(128 + signum)     # unwinds: numba removes its temporary cache file


def main(argv: list[str]) -> int:
    """Child: compile the named plan kernels in plan order; stop early when the parent
    (argv[0], a pid) has gone or the cache directory (argv[1]) is not this package's."""
    parent, cache, names = int(argv[0]), argv[1], set(argv[2:])
    signal.signal(signal.SIGTERM, _exit_on_signal)
    signal.signal(signal.SIGALRM, _exit_on_signal)
    signal.alarm(TIMEOUT_S)
    from passivewalk.infra.cache import configure
    if str(configure()) != cache:
        return 2
    done = 0
    for module, name, args in PLAN + AFTER_STEP:
        if f"{module}:{name}" not in names:
            continue
        if (module, name, args) in AFTER_STEP:
            # wait for the parent's step kernel: compiling it here would only repeat it
            while not _saved("passivewalk.solvers.stepmap", "_step_kernel") \
                    and os.getppid() == parent:
                time.sleep(0.2)
        if os.getppid() != parent:
            break
        try:
            dispatcher(module, name).compile(signature(args))
            done += 1
        except Exception:         # the parent compiles whatever is missing
            continue
    return 0 if done == len(names) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
