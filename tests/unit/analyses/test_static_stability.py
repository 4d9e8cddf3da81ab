"""The static-stability boundary with torus feet (R2 > 0), derived from the geometry.

Independent route: the walker standing on both feet with parallel legs is one
rigid body rolling on the ground about its body y axis.  Its potential at a roll
angle theta is the height of the centre of mass above the lowest point of the
rolled foot surface, found by minimising over the torus's surface parameters
(no curvature formula used).  Upright is a potential minimum iff the second
difference U(h) + U(-h) - 2 U(0) is positive; bisection on Zcm (or R2) of that sign
gives the boundary.  The branch events, the optimiser's constraint and its
verification are checked against it.  (The CI study has R2 = 0 and no branch in
Zcm, R1 or R2.)
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import minimize

from passivewalk.analyses.branches import static_margin, walker_boundaries, walker_branch
from passivewalk.model.parameters import PARAM_NAMES, ParameterWarning, get_preset
from passivewalk.solvers.branch import BranchSettings

PAPER = get_preset("coleman2001").params


def _params(**changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return PAPER.replace(**changes)


def _roll(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _surface(R1, R2, t, b):
    """A point of the foot's torus in the leg's body frame: body point (0, 0, R1 + R2)
    + R1 w(t) + R2 (cos b w(t) + sin b e_y), w(t) = (sin t, 0, -cos t)."""
    w = np.array([np.sin(t), 0.0, -np.cos(t)])
    return np.array([0.0, 0.0, R1 + R2]) + R1 * w + R2 * (np.cos(b) * w + np.sin(b) * np.array([0, 1.0, 0]))


def _potential(R1, R2, Zcm, theta, Xcm=0.0):
    """Height of the centre of mass above the ground when the rigid walker is rolled
    by theta about its body y axis (the ground touches the surface's lowest point)."""
    R = _roll(theta)
    height = lambda v: float((R @ _surface(R1, R2, v[0], v[1]))[2])
    best = minimize(height, x0=[-theta, 0.1], method="Nelder-Mead",
                    options={"xatol": 1e-11, "fatol": 1e-15, "maxiter": 4000})
    low = min(best.fun, height([-theta, 0.0]))
    return float((R @ np.array([Xcm, 0.0, Zcm]))[2]) - low


def _stable(R1, R2, Zcm, h=0.05) -> bool:
    """Upright is a potential minimum (second difference in the roll angle)."""
    U = lambda th: _potential(R1, R2, Zcm, th)
    return U(h) + U(-h) - 2 * U(0.0) > 0


def _bisect(stable_at, lo, hi, tol=1e-10):
    """The value where ``stable_at`` switches (stable at lo, not at hi)."""
    assert stable_at(lo) and not stable_at(hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable_at(mid) else (lo, mid)
    return 0.5 * (lo + hi)


FEET = [(0.1236, 0.02), (0.06, 0.06), (0.0, 0.1), (0.1236, 0.0)]


@pytest.mark.parametrize("R1,R2", FEET)
def test_static_margin_vanishes_on_the_geometric_boundary(R1, R2):
    z_star = _bisect(lambda z: _stable(R1, R2, z), 0.0, 0.9)
    assert static_margin(_params(R1=R1, R2=R2, Zcm=z_star)) == pytest.approx(0.0, abs=1e-8)
    # the sign: positive where the walker cannot stand
    assert static_margin(_params(R1=R1, R2=R2, Zcm=z_star + 1e-3)) > 0
    assert static_margin(_params(R1=R1, R2=R2, Zcm=z_star - 1e-3)) < 0
    # the branch's boundary function along Zcm, R1 and R2 agrees
    for name, value in (("Zcm", z_star), ("R1", R1), ("R2", R2)):
        base = _params(R1=R1, R2=R2, Zcm=z_star)
        g = dict((b.name, b.func) for b in walker_boundaries(base, name))["static_stability"]
        pt = type("P", (), {"p": value})()
        assert g(pt) == pytest.approx(0.0, abs=1e-8), name


def test_the_geometric_criterion_can_fail():
    # R1 alone is not the boundary for R2 > 0: between R1 and R1 + R2 the walker stands
    assert _stable(0.1236, 0.02, 0.1236 + 0.01)
    assert not _stable(0.1236, 0.02, 0.1436 + 0.01)


def test_branch_along_zcm_locates_static_stability_with_torus_feet():
    z_star = _bisect(lambda z: _stable(0.1236, 0.02, z), 0.0, 0.9)
    res = walker_branch("Zcm", changes={"R2": 0.02},
                        settings=BranchSettings(target=0.14, directions=(-1,),
                                                follow_period_doubling=False))
    ev = [e for e in res.events if e["type"] == "static_stability"]
    assert len(ev) == 1 and ev[0]["located"]
    assert ev[0]["value"] == pytest.approx(z_star, abs=1e-9)
    assert ev[0]["params"]["R2"] == 0.02


def test_branch_along_r2_locates_static_stability():
    zcm = 0.16
    r2_star = _bisect(lambda r2: not _stable(0.1236, r2, zcm), 0.0, 0.1)
    res = walker_branch("R2", changes={"Zcm": zcm},
                        settings=BranchSettings(target=0.05, directions=(1,),
                                                follow_period_doubling=False))
    ev = [e for e in res.events if e["type"] == "static_stability"]
    assert len(ev) == 1 and ev[0]["value"] == pytest.approx(r2_star, abs=1e-9)


#: Between R1 and R1 + R2 the walker can stand (the geometric criterion above): the
#: optimiser must reject it.
STANDS = {"R2": 0.02, "Zcm": 0.135}


def test_optimiser_rejects_a_walker_that_can_stand_on_torus_feet():
    from passivewalk.analyses.optimize.objective import Evaluator, make_problem
    assert _stable(0.1236, STANDS["R2"], STANDS["Zcm"])
    pr = make_problem(["Zcm"], {"Zcm": (0.1, 0.4)}, fixed={"R2": STANDS["R2"]})
    rec, _ = Evaluator(pr).evaluate_one(pr.space.to_unit([STANDS["Zcm"]]))
    assert rec["static_margin"] == pytest.approx(STANDS["Zcm"] - 0.1436, abs=1e-12)
    assert rec["status"] == "infeasible" and "could stand" in rec["reason"]


@pytest.fixture(scope="module")
def standing_record():
    from passivewalk.analyses.gait import solve_gait
    sol = solve_gait("coleman2001", STANDS)
    assert sol.status == "ok", sol.reason
    p = _params(**STANDS)
    rec = dict(zip(PARAM_NAMES, p.as_array().tolist()))
    rec.update(zip(("phi", "psi", "theta_st", "theta_sw", "dphi", "dpsi", "dtheta_st",
                    "dtheta_sw"), sol.fixed_point.state.tolist()))
    return rec


def test_verification_rejects_a_walker_that_can_stand_on_torus_feet(standing_record):
    from passivewalk.analyses.optimize.objective import make_problem
    from passivewalk.analyses.optimize.verify import verify_record
    pr = make_problem(["Zcm"], fixed={"R2": STANDS["R2"]})
    out = verify_record(pr, standing_record)
    assert out["status"] == "ok"
    assert out["constraints"]["static_margin"] == pytest.approx(STANDS["Zcm"] - 0.1436,
                                                               abs=1e-12)
    assert out["constraint_ok"]["static_margin"] is False and out["verified"] is False
