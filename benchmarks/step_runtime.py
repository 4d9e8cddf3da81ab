"""Runtime of Walker.step, step_jacobian and find_fixed_point at the coleman2001 gait.

    PYTHONPATH=src python benchmarks/step_runtime.py     # one JSON line, seconds

Minimum over many calls (robust on a shared machine); run two versions (or two
NUMBA_OPT levels, each with its own PASSIVEWALK_CACHE_DIR) alternately to compare.
J00 and x0 are printed to check that the versions compute the same step.
"""
import json, time, sys
import numpy as np
from passivewalk import get_preset, Walker, find_fixed_point
pre = get_preset("coleman2001")
w = Walker(pre.params)
x = np.array(pre.state)
w.step(x); w.step_jacobian(x); find_fixed_point(w, x)   # compile / load
def med(f, n):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter(); f(); ts.append(time.perf_counter() - t0)
    return float(np.min(ts))
out = {"step": med(lambda: w.step(x), 200), "step_jacobian": med(lambda: w.step_jacobian(x), 50),
       "fixed_point": med(lambda: find_fixed_point(w, x), 20)}
r = w.step_jacobian(x)
out["J00"] = float(r.jacobian[0, 0]); out["x0"] = float(r.state[0])
print(json.dumps(out))
