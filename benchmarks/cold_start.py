"""First start with an empty numba cache, then a warm start; and where compile time goes.

    python benchmarks/cold_start.py [--command fixed-point] [--no-warm] [--profile] [--top 20]

Each case runs in subprocesses with ``PASSIVEWALK_CACHE_DIR`` set to a new empty
directory:

- ``cold``: ``passivewalk <command>`` alone: it compiles the kernels it needs while
  one helper process compiles the generated equations into the same cache
  (:mod:`passivewalk.solvers.compile_helper`; ``PASSIVEWALK_COMPILE_HELPER=0`` for
  one process).
- ``warm_then_command``: ``passivewalk warm`` (the kernel groups compiled in two
  processes at once: :mod:`passivewalk.solvers.warmup`), then the command, timed
  together (``--no-warm`` skips this case).
- ``warm``: the command once more, with the cache of ``cold`` filled: it loads.

Prints wall-clock and CPU seconds (user + system of the subprocesses, the warm-up's
compile processes included) of each, and the load average before and after (CPU
seconds are the better measure on a shared machine).

``--profile`` adds a cold run in a fresh cache that records numba's
``numba:compile`` events: CPU seconds per compiled signature, its own ("self",
without the kernels it compiles on the way) and inclusive, the largest first.
The profiler imports passivewalk before numba, so it compiles at the same
``NUMBA_OPT`` as the command.  Prints JSON at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

_PROFILER = r"""
import collections, json, sys, time
import passivewalk    # first: sets NUMBA_OPT (passivewalk.infra.cache) before numba is imported
from numba.core import event as ev
stack, incl, own = [], collections.Counter(), collections.Counter()
class Listener(ev.Listener):
    def on_start(self, e):
        d = e.data["dispatcher"]
        stack.append([f"{d.py_func.__module__}.{d.py_func.__qualname__}{tuple(e.data['args'])}",
                      time.process_time(), 0.0])
    def on_end(self, e):
        name, t0, child = stack.pop()
        dt = time.process_time() - t0
        incl[name] += dt
        own[name] += dt - child
        if stack:
            stack[-1][2] += dt
ev.register("numba:compile", Listener())
from passivewalk import cli
try:
    cli.main(sys.argv[1:])
except SystemExit:
    pass
json.dump({"self": dict(own), "inclusive": dict(incl)}, open(sys.argv[0] + ".json", "w"))
"""


def _run(cmd: list[str], cache: str, *more: list[str]) -> dict[str, float]:
    """Wall and CPU seconds of ``cmd`` (then of each of ``more``) run one after the other."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PASSIVEWALK_CACHE_DIR"] = cache
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    for c in (cmd, *more):
        subprocess.run(c, env=env, check=True, stdout=subprocess.DEVNULL, timeout=1800)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--command", default="fixed-point", help="passivewalk subcommand")
    ap.add_argument("--profile", action="store_true", help="compile time per kernel")
    ap.add_argument("--no-warm", action="store_true", help="skip passivewalk warm + command")
    ap.add_argument("--top", type=int, default=20)
    args = ap.parse_args()
    cmd = [sys.executable, "-m", "passivewalk", *args.command.split()]
    warm = [sys.executable, "-m", "passivewalk", "warm"]
    out: dict = {"command": "passivewalk " + args.command, "load_average": os.getloadavg()}
    with tempfile.TemporaryDirectory() as cache:
        out["cold"] = _run(cmd, cache)
        out["warm"] = _run(cmd, cache)
    if not args.no_warm:
        with tempfile.TemporaryDirectory() as cache:
            out["warm_then_command"] = _run(warm, cache, cmd)
    out["load_average_after"] = os.getloadavg()
    for case in ("cold", "warm_then_command", "warm"):
        if case in out:
            print(f"{case}: {out[case]['wall_s']} s wall, {out[case]['cpu_s']} s CPU")
    if args.profile:
        with tempfile.TemporaryDirectory() as cache:
            script = os.path.join(cache, "profile_compile.py")
            with open(script, "w") as fh:
                fh.write(_PROFILER)
            _run([sys.executable, script, *args.command.split()], os.path.join(cache, "c"))
            with open(script + ".json") as fh:
                prof = json.load(fh)
        rows = sorted(prof["self"].items(), key=lambda kv: -kv[1])
        out["compile_self_s_total"] = round(sum(prof["self"].values()), 2)
        out["compile_top"] = [{"kernel": k, "self_s": round(v, 2),
                               "inclusive_s": round(prof["inclusive"][k], 2)}
                              for k, v in rows[:args.top]]
        print(f"compile CPU (sum of self): {out['compile_self_s_total']} s")
        for r in out["compile_top"]:
            print(f"{r['self_s']:7.2f} self {r['inclusive_s']:7.2f} incl  {r['kernel'][:140]}")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
