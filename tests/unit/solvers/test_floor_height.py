"""The floor-height step map P(q; h) (issue 21): h = 0 is today's map bit for bit,
B = dP/dh exact against central differences, trips, mid-swing landings, continuity."""

import json
from pathlib import Path

import numpy as np
import pytest

from passivewalk.solvers.floor import floor_derivative
from passivewalk.solvers.metrics import record_stance

#: today's step map (before the floor height existed), captured at commit 94b252d by
#: scripts/capture_stepmap_reference.py (Walker.step and step_jacobian, hex floats)
REFERENCE = Path(__file__).parent / "data" / "stepmap_h0_reference.json"


def _hex(values):
    return np.array([float.fromhex(v) for v in values])


@pytest.mark.parametrize("h", [None, 0.0, -0.0])
def test_h0_is_todays_step_map_bit_for_bit(walker, h):
    ref = json.loads(REFERENCE.read_text())
    kw = {} if h is None else {"h": h}
    statuses = []
    for s in ref["steps"]:
        x = _hex(s["x"])
        r, rj = walker.step(x, **kw), walker.step_jacobian(x, **kw)
        statuses.append(r.status)
        assert r.status == s["status"] and rj.status == s["jac_status"]
        assert np.array_equal(r.state, _hex(s["state"]), equal_nan=True)
        assert r.period == float.fromhex(s["period"])
        assert r.min_clearance == float.fromhex(s["min_clearance"])
        assert r.min_normal_force == float.fromhex(s["min_normal_force"])
        assert r.nfev == s["nfev"]
        assert np.array_equal(rj.state, _hex(s["jac_state"]), equal_nan=True)
        assert rj.period == float.fromhex(s["jac_period"])
        if s["jacobian"] is None:
            assert rj.jacobian is None
        else:
            assert np.array_equal(rj.jacobian.ravel(), _hex(s["jacobian"]))
    assert "ok" in statuses and "scuff" in statuses       # both kinds of outcome covered


def test_floor_derivative_matches_central_differences(walker, gait):
    q = gait.state
    res, ds = record_stance(walker, q, h=0.0)
    B = floor_derivative(ds.y[-1], walker.params.as_array())
    assert np.array_equal(res.state, walker.step(q).state)      # the recorded step is P
    errs = []
    for d in (1e-3, 1e-4, 1e-5):
        Bc = (walker.step(q, h=d).state - walker.step(q, h=-d).state) / (2 * d)
        errs.append(np.max(np.abs(Bc - B)) / np.max(np.abs(B)))
    # O(d^2) truncation: each tenfold smaller step cuts the error ~100x
    assert errs[2] < 1e-7 and errs[1] < 0.03 * errs[0] and errs[2] < 0.03 * errs[1], errs
    # the saltation sign: lowering the floor delays the heelstrike
    assert walker.step(q, h=1e-3).period > walker.step(q).period > walker.step(q, h=-1e-3).period


def test_event_is_on_the_floor_and_clearance_on_the_stance_plane(walker, gait):
    from passivewalk.model.dynamics import foot_height
    p = walker.params.as_array()
    base = walker.step(gait.state)
    for h in (0.01, -0.01):
        res, ds = record_stance(walker, gait.state, h=h)
        assert res.success, res.reason
        assert abs(foot_height(np.ascontiguousarray(ds.y[-1]), p) + h) <= 1e-12
        # the mid-swing dip (above both floors) is measured from the stance plane
        assert res.min_clearance == pytest.approx(base.min_clearance, abs=1e-9)


def test_trip_on_a_step_up_higher_than_the_foot_rises(walker, gait):
    top = walker.step(gait.state).details["max_height"]      # highest h_sw of the step
    assert 0.03 < top < 0.04
    assert walker.step(gait.state, h=-(top - 1e-3)).status == "ok"
    r = walker.step(gait.state, h=-(top + 1e-3))
    assert r.status == "trip" and "trip" in r.reason
    # a raised floor never reached (the foot stays below it) at any height above the top
    assert walker.step(gait.state, h=-0.2).status == "trip"


def test_mid_swing_landing_on_a_raised_floor(walker, gait):
    # The paper's gait: h_sw rises to ~0.005 early (t ~ 0.14), dips to ~0.0028 (t ~ 0.28)
    # and lands at t ~ 1.007.  A floor raised to 0.004 is reached on the dip: the first
    # downward crossing counts, mid-swing, where the foot is behind the stance leg.
    r = walker.step(gait.state, h=-0.004)
    assert r.status == "scuff" and 0.14 < r.period < 0.28, (r.status, r.period)
    # a floor raised above the early hump: the foot first rises above it late, lands early
    r = walker.step(gait.state, h=-0.01)
    assert r.success and 0.5 < r.period < walker.step(gait.state).period


def test_mid_swing_dip_below_the_stance_plane_onto_a_lowered_floor(walker, gait):
    # A slower start that scuffs the stance plane mid-swing (h = 0) passes above a floor
    # 1 cm lower and lands on it; the dip is still reported against the stance plane.
    x = gait.state + np.array([0, 0, 0, 0, 0, 0, -0.2, 0.0])
    assert walker.step(x).status == "scuff"
    r = walker.step(x, h=0.01)
    assert r.success and r.min_clearance < 0.0 and r.period > 1.0, (r.status, r.min_clearance)


def test_small_floor_heights_are_continuous(walker, gait):
    P0 = walker.step(gait.state).state
    prev = None
    for h in (1e-4, 1e-6, 1e-8, 1e-10):
        d = max(np.max(np.abs(walker.step(gait.state, h=s * h).state - P0)) for s in (1, -1))
        assert d < 10 * h      # |B| ~ 4: linear in h
        if prev is not None:
            assert d < prev
        prev = d


@pytest.mark.parametrize("h", [3e-3, -2e-3])
def test_after_a_floor_step_the_old_stance_foot_is_h_above_the_new_stance_plane(walker, gait, h):
    from passivewalk.model.dynamics import foot_height
    p = walker.params.as_array()
    x1 = walker.step(gait.state, h=h).state
    # geometry of the impact: the new contact is h below the old stance plane
    assert foot_height(x1, p) == pytest.approx(h, abs=1e-14)
    # walking on from there needs no ground tolerance (the foot starts off the plane)
    assert walker.step(x1, ground_tol=np.inf).success
    if h < 0:
        assert walker.step(x1).status == "invalid_state"
