"""Contact force, friction ratios and their located extrema, checked independently.

- the ground force by Newton's law for the whole walker, F = sum m (a_G - g), with
  the absolute accelerations from central differences (in time) of the generated
  centre-of-mass velocities, at several states of a step (disc, torus, sphere feet);
  the shortcut docs/model.md warns of (second differences of contact-relative
  positions) gets the tangential force wrong;
- the located least normal force and largest friction ratio against a brute-force
  sampling (20,000 points) of a fine re-integration by scipy's DOP853.
"""

import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from passivewalk import Walker, find_fixed_point
from passivewalk.model import dynamics as D
from passivewalk.model.contact import contact_ratio, ground_force
from passivewalk.model.parameters import ParameterWarning
from passivewalk.solvers.metrics import record_stance

FEET = {"disc": {}, "torus": {"R2": 0.02}, "sphere": {"R1": 0.0, "R2": 0.1}}


def _walker(preset, changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return Walker(preset.params.replace(**changes))


def _com_velocity_sum(x, p):
    vel = np.empty((3, 5))
    D.velocities(x[:4], x[4:], p, vel)
    return vel[:, 1] + vel[:, 2]


def _rel_com_sum(x, p):
    pts = np.empty((3, 7))
    D.points(x[:4], p, pts)
    return pts[:, 1] + pts[:, 4]


@pytest.mark.parametrize("foot", list(FEET))
def test_ground_force_is_newtons_law_for_the_whole_walker(preset, foot):
    w = _walker(preset, FEET[foot])
    p = w.params.as_array()
    g = np.array([np.sin(p[0]), 0.0, -np.cos(p[0])])
    res, ds = record_stance(w, np.array(preset.state))
    assert res.success, res.reason
    h = 3e-5         # truncation ~5e-9, rounding ~1e-11
    worst_shortcut = 0.0
    for t in np.linspace(0.1, 0.9, 5) * res.period:
        x = ds.state(t)
        # absolute accelerations of the centres of mass: central differences in time
        # of the generated velocities along the (dense-output) trajectory
        a = (_com_velocity_sum(ds.state(t + h), p) - _com_velocity_sum(ds.state(t - h), p)) / (2 * h)
        F_newton = a - 2 * g
        F = np.empty(3)
        ground_force(x, p, F)
        np.testing.assert_allclose(F, F_newton, rtol=0, atol=3e-8)
        # the shortcut: second differences of positions relative to the moving contact
        rel = (_rel_com_sum(ds.state(t + h), p) - 2 * _rel_com_sum(x, p)
               + _rel_com_sum(ds.state(t - h), p)) / h**2
        worst_shortcut = max(worst_shortcut, np.max(np.abs((rel - 2 * g)[:2] - F[:2])))
    if w.params.R1 + w.params.R2 > 0:
        assert worst_shortcut > 1e-3     # the contact point moves: tangential force wrong


def _brute_force(walker, x0, period, n=20000):
    p = walker.params.as_array()
    sol = solve_ivp(lambda t, y: D.rhs_py(y, p), (0.0, period), x0, method="DOP853",
                    rtol=1e-13, atol=1e-13, dense_output=True)
    ts = np.linspace(0.0, period, n)
    X = sol.sol(ts).T
    vals = np.array([contact_ratio(np.ascontiguousarray(x), p) for x in X])
    return ts, vals[:, 0], vals[:, 1]


@pytest.mark.parametrize("foot", ["disc", "torus"])
def test_located_extrema_match_brute_force_sampling(preset, foot):
    w = _walker(preset, FEET[foot])
    fp = find_fixed_point(w, np.array(preset.state), metrics=True)
    assert fp.success, fp.reason
    m = fp.metrics
    assert m.status == "ok"
    ts, N, R = _brute_force(w, fp.state, fp.period)
    dt = ts[1] - ts[0]
    # the brute-force sampling can only miss the extremum by O(dt^2) (~1e-9 here)
    assert m.min_normal_force <= N.min() + 1e-10
    assert N.min() - m.min_normal_force <= 1e-8
    assert m.friction_required >= R.max() - 1e-10
    assert m.friction_required - R.max() <= 1e-8
    assert abs(m.t_min_normal_force - ts[np.argmin(N)]) <= 2 * dt
    assert abs(m.t_friction_required - ts[np.argmax(R)]) <= 2 * dt
    # the value sampled at the integrator's accepted steps misses the minimum
    assert fp.min_normal_force - m.min_normal_force > 1e-5
    # heelstrike: a positive normal impulse, a finite friction ratio
    assert m.normal_impulse > 0 and 0 < m.impulse_friction_required < 10


def test_metrics_of_a_failed_step_are_a_status(walker):
    x = np.full(8, np.nan)
    m = walker.gait_metrics(x)
    assert m.status != "ok" and np.isnan(m.friction_required) and m.reason


def test_trajectory_friction_ratio_is_bounded_by_the_located_maximum(walker, gait):
    from passivewalk.analyses.trajectory import simulate_gait
    m = walker.gait_metrics(gait.state)
    traj = simulate_gait(walker.params, gait.state, 1, samples_per_step=400)
    assert np.all(np.isfinite(traj.friction_ratio))
    assert traj.friction_ratio.max() <= m.friction_required + 1e-7
    assert traj.friction_ratio.max() >= m.friction_required - 1e-4
    assert traj.normal_force.min() >= m.min_normal_force - 1e-7
