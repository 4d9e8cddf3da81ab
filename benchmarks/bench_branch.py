"""Benchmark: a branch of the walker's gaits, 200 points with located events, one core.

    PYTHONPATH=src NUMBA_NUM_THREADS=1 python benchmarks/bench_branch.py [--param W] [--points 200]

Budget (issue 10): <= 10 s.  Times the continuation from the paper's gait along the
parameter (both directions by default, up to --points regular points each), all events located to 1e-13 in
arclength; the numba kernels are compiled (or loaded from the cache) before timing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from passivewalk import Walker, get_preset
from passivewalk.analyses.branches import walker_branch
from passivewalk.solvers.branch import BranchSettings


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--param", default="W")
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--direction", type=int, default=0, choices=(1, -1, 0),
                    help="1 or -1: one direction; 0 (default): both")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    pre = get_preset("coleman2001")
    Walker(pre.params).step_jacobian(np.array(pre.state))         # compile / load cache
    times = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        res = walker_branch(a.param, settings=BranchSettings(
            max_points=a.points, directions=(a.direction,) if a.direction else (1, -1),
            follow_period_doubling=False))
        times.append(time.perf_counter() - t)
    regular = sum(p["point_type"] == "regular" for p in res.points)
    kinds = {}
    for e in res.events:
        kinds[e["type"]] = kinds.get(e["type"], 0) + 1
    print(f"branch along {a.param} (direction {a.direction:+d}): {len(res.points)} points "
          f"({regular} regular), events {kinds}")
    print(f"time: best {min(times):.2f} s, median {float(np.median(times)):.2f} s "
          f"over {a.repeats} runs (budget 10 s)")


if __name__ == "__main__":
    main()
