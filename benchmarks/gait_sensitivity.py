"""The walker's gait sensitivity norm for the floor-height disturbance (issue 21).

    PYTHONPATH=src python benchmarks/gait_sensitivity.py [PRESET]   # one JSON line
    PYTHONPATH=src python benchmarks/gait_sensitivity.py --optimum OPT.json
        # the gait of `passivewalk optimize --json > OPT.json` (its params and state)

Prints max|lambda|, GSN whole and per indicator (tau, s), B = dP/dh, C, D, the
indicators at q*, the central differences' relative change from delta to 2 delta,
and the best of 10 timings (s) of floor_sensitivity (37 recorded steps: q*, then +-delta and
+-2 delta in 8 state directions and in h), of floor_sensitivity(check=False) (19 steps) and of find_fixed_point
from q* (Newton, exact Jacobian).
"""
import json, sys, time
import numpy as np
from passivewalk import Walker, find_fixed_point, get_preset
from passivewalk.analyses.robustness.linear import gait_sensitivity_norm
from passivewalk.analyses.robustness.sensitivity import floor_sensitivity
from passivewalk.model.parameters import Parameters
if sys.argv[1:2] == ["--optimum"]:
    opt = json.load(open(sys.argv[2]))
    name, params, state = sys.argv[2], Parameters(**opt["params"]), np.array(opt["state"])
else:
    name = sys.argv[1] if len(sys.argv) > 1 else "coleman2001"
    pre = get_preset(name)
    params, state = pre.params, np.array(pre.state)
w = Walker(params)
fp = find_fixed_point(w, state)
fs = floor_sensitivity(w, fp.state)                  # compile / load


def best(f, n=10):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter(); f(); ts.append(time.perf_counter() - t0)
    return min(ts)


sec = best(lambda: floor_sensitivity(w, fp.state))
sec_nocheck = best(lambda: floor_sensitivity(w, fp.state, check=False))
sec_fp = best(lambda: find_fixed_point(w, fp.state))
gs = gait_sensitivity_norm(fp.jacobian, fs.B, fs.C, fs.D)
print(json.dumps({"gait": name, "status": fp.status,
                  "max_abs_eigenvalue": float(np.max(np.abs(fp.eigenvalues))),
                  "gsn": gs.gsn, "gsn_tau": gs.parts[0], "gsn_s": gs.parts[1],
                  "tau": fs.g[0], "s": fs.g[1], "B": fs.B.tolist(), "C": fs.C.tolist(),
                  "D": fs.D.tolist(), "fd_step": fs.fd_step, "fd_change": fs.fd_change,
                  "seconds": sec, "seconds_no_check": sec_nocheck,
                  "seconds_fixed_point": sec_fp}))
