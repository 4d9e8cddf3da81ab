"""Capture the step map (hex floats) on the paper's gait and perturbed states.

    PYTHONPATH=src python scripts/capture_stepmap_reference.py COMMIT OUT.json

Run at commit 94b252d (before the floor height existed) to write
tests/unit/solvers/data/stepmap_h0_reference.json, which
tests/unit/solvers/test_floor_height.py compares h = 0 against bit for bit.
States: q*, three perturbations of the heading and the rates by ~1e-3 (the swing
foot stays on the ground), one slower start that scuffs, one far-off start.
"""
import json, sys
import numpy as np
from passivewalk import Walker, find_fixed_point, get_preset
pre = get_preset("coleman2001")
w = Walker(pre.params)
fp = find_fixed_point(w, np.array(pre.state))
q = np.array(fp.state)
rng = np.random.default_rng(21)
d = 1e-3 * rng.standard_normal((3, 8)); d[:, 1:4] = 0.0   # keep the swing foot on the ground
states = [q] + [q + di for di in d]
states.append(q + np.array([0, 0, 0, 0, 0, 0, -0.2, 0.0]))  # slower: another outcome
states.append(q + np.array([0, 0, 0, 0, 0, 0, 0.3, -0.5]))   # far off: some other outcome
out = []
for x in states:
    r = w.step(x); rj = w.step_jacobian(x)
    out.append({"x": [v.hex() for v in x], "status": r.status, "state": [v.hex() for v in r.state],
                "period": r.period.hex(), "min_clearance": r.min_clearance.hex(),
                "min_normal_force": r.min_normal_force.hex(), "nfev": r.nfev,
                "jac_status": rj.status,
                "jacobian": None if rj.jacobian is None else [v.hex() for v in rj.jacobian.ravel()],
                "jac_state": [v.hex() for v in rj.state], "jac_period": rj.period.hex()})
json.dump({"commit": sys.argv[1], "steps": out}, open(sys.argv[2], "w"), indent=0)
print([o["status"] for o in out], [o["jac_status"] for o in out])
