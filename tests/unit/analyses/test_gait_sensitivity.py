"""The walker's gait sensitivity norm (issue 21): the Lyapunov sum against the explicit
sum over steps, D_tau exact against central differences, C converging, failures as data."""

import numpy as np
import pytest

from passivewalk.analyses.robustness.linear import gait_sensitivity_norm
from passivewalk.analyses.robustness.sensitivity import (floor_sensitivity, gait_indicators,
                                                         gait_sensitivity)
from passivewalk.solvers.floor import step_length
from passivewalk.solvers.metrics import record_stance


@pytest.fixture(scope="module")
def floor_lin(walker, gait):
    return floor_sensitivity(walker, gait.state)


def test_gsn_equals_the_explicit_sum_over_steps(walker, gait, floor_lin):
    fs = floor_lin
    gs = gait_sensitivity(walker, gait)
    assert gs.status == "ok"
    J = gait.jacobian
    tail, v = np.zeros(2), fs.B.copy()
    for _ in range(2000):          # max|lambda| = 0.839 at the paper's gait: 0.839^2000 ~ 1e-153
        tail += (fs.C @ v) ** 2
        v = J @ v
    parts = np.sqrt(fs.D ** 2 + tail)
    assert gs.parts == pytest.approx(tuple(parts), rel=1e-10)
    assert gs.gsn == pytest.approx(np.sqrt(np.sum(parts ** 2)), rel=1e-10)
    # the magnitude for the paper's gait (independently measured: ~39)
    assert 30 < gs.gsn < 50


def test_period_derivative_exact_against_central_differences(walker, gait, floor_lin):
    d = 1e-5
    tp = gait_indicators(walker, gait.state, d)[0][0]
    tm = gait_indicators(walker, gait.state, -d)[0][0]
    assert floor_lin.D[0] == pytest.approx((tp - tm) / (2 * d), rel=1e-7)


def test_central_differences_converged(walker, gait, floor_lin):
    assert floor_lin.fd_change < 1e-5
    coarse = floor_sensitivity(walker, gait.state, fd_step=1e-3)
    # O(delta^2): at 100x the step the estimate moves by far more than at 2x
    assert np.max(np.abs(coarse.C - floor_lin.C)) / np.max(np.abs(floor_lin.C)) > floor_lin.fd_change
    assert np.allclose(coarse.C, floor_lin.C, rtol=0, atol=1e-3)
    # without the check: the same delta estimates, no change measured
    fast = floor_sensitivity(walker, gait.state, check=False)
    assert np.array_equal(fast.C, floor_lin.C) and np.array_equal(fast.D, floor_lin.D)
    assert np.isnan(fast.fd_change)


def test_one_sided_differences_in_h_agree_with_D(walker, gait, floor_lin):
    # s(q*; h) - s(q*; 0) for small h is D_s h: the same number from a one-sided check
    g0 = floor_lin.g
    h = 1e-6
    gh = gait_indicators(walker, gait.state, h)[0]
    assert (gh - g0) / h == pytest.approx(floor_lin.D, rel=1e-4)


def test_failed_step_is_a_status(walker, gait):
    bad = gait.state + np.array([0, 0, 0, 0, 0, 0, -0.2, 0.0])   # scuffs mid-swing
    fs = floor_sensitivity(walker, bad)
    assert fs.status == "scuff" and "mid-swing" in fs.reason and np.isnan(fs.B).all()


def test_step_length_is_the_distance_between_footprints(walker, gait, preset):
    from passivewalk.analyses.trajectory import simulate_gait
    res, ds = record_stance(walker, gait.state)
    s = step_length(ds)
    tr = simulate_gait(preset.params, gait.state, 1)
    # the trajectory's new contact point: trapezoid-rule contact roll, error ~1e-6
    assert s == pytest.approx(tr.points[-1][0, 6] - tr.origin[0][0], abs=1e-5)
    assert 0.2 < s < 0.3
