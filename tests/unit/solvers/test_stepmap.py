"""The step map: agreement of routes, convergence, events, and every failure status."""

import numpy as np
import pytest

from passivewalk.model import dynamics as D
from passivewalk.solvers.reference import ReferenceWalker
from passivewalk.solvers.stepmap import Options, Walker


def test_paper_fixed_point_maps_to_itself_within_rounding(walker, preset, p):
    x = np.array(preset.state)
    assert abs(D.foot_height(x, p)) < 2e-6     # printed q* is rounded to 5 decimals
    r = walker.step(x)
    assert r.success, r.reason
    assert np.max(np.abs(r.state - x)) < 2.5e-5
    assert r.period == pytest.approx(preset.period, abs=2e-5)
    assert r.min_clearance > 0 and r.min_normal_force > 0
    assert abs(D.foot_height(r.state, p)) <= 1e-14  # every image lies on the section (polished)


def test_compiled_and_reference_paths_agree(walker, preset):
    x = np.array(preset.state)
    ref = ReferenceWalker(preset.params, rtol=1e-12, atol=1e-12).step(x)
    r = walker.step(x)
    assert ref["status"] == "ok"
    np.testing.assert_allclose(r.state, ref["state"], rtol=0, atol=1e-10)
    assert r.period == pytest.approx(ref["period"], abs=1e-10)


def test_results_converge_as_tolerance_tightens(preset):
    x = np.array(preset.state)
    best = Walker(preset.params, Options(rtol=1e-14, atol=1e-14)).step(x)
    errs = []
    for tol in (1e-6, 1e-8, 1e-10, 1e-12):
        r = Walker(preset.params, Options(rtol=tol, atol=tol)).step(x)
        errs.append(max(np.max(np.abs(r.state - best.state)), abs(r.period - best.period)))
    assert all(b < a for a, b in zip(errs, errs[1:])), errs
    assert errs[-1] < 1e-10
    assert errs[0] > 1e-9      # the loose tolerance really is worse


def test_recorded_trajectory_ends_on_the_ground(walker, preset, p):
    r = walker.step(np.array(preset.state), record=1000)
    t, xs = r.details["t"], r.details["x"]
    assert t[0] == 0 and t[-1] == pytest.approx(r.period, abs=1e-15)
    assert np.all(np.diff(t) > 0)
    hs = np.array([D.foot_height(x, p) for x in xs])
    assert abs(hs[-1]) <= 1e-14 and np.all(hs[1:-1] > 0)   # event polished to 1e-14
    # clearance: the interior minimum of h_sw (between its first and last peak),
    # located on the dense output, so at or below every sample there
    peaks = [i for i in range(1, len(hs) - 1) if hs[i - 1] < hs[i] > hs[i + 1]]
    between = hs[peaks[0]:peaks[-1] + 1]
    assert len(peaks) >= 2
    assert r.min_clearance <= between.min() + 1e-15
    # ... and equal, to 1e-10, to the minimum located independently: scipy DOP853 at
    # rtol 1e-13 with dense output, h_sw minimised by bounded Brent between the peaks
    from scipy.integrate import solve_ivp
    from scipy.optimize import minimize_scalar
    sol = solve_ivp(lambda _t, x: D.rhs_py(x, p), (0, r.period), xs[0], method="DOP853",
                    rtol=1e-13, atol=1e-13, dense_output=True)
    grid = np.linspace(t[peaks[0]], t[peaks[-1]], 2001)
    hg = np.array([D.foot_height(sol.sol(s), p) for s in grid])
    i = int(np.argmin(hg))
    m = minimize_scalar(lambda s: D.foot_height(sol.sol(s), p), method="bounded",
                        bounds=(grid[max(i - 1, 0)], grid[min(i + 1, 2000)]),
                        options={"xatol": 1e-12})
    assert r.min_clearance == pytest.approx(m.fun, abs=1e-10)


# Constructed failures: each perturbation of q* (no section check) and the status it must give.
FAILURES = [
    (1, +0.5, "fell", "hip height"),
    (6, +1.0, "stance_liftoff", "normal force"),
    (5, +0.2, "scuff", "mid-swing"),
    (6, +0.5, "no_separation", "would not leave the ground"),
]


def test_dense_recording_is_the_same_step(walker, preset, p):
    """``step(record=m, dense=True)``: the same step as without recording, and each
    recorded step's dense interpolant ends at the next recorded state (s = 1) and starts
    at its own (s = 0); the last state is the polished heelstrike, which the last
    interpolant meets to the integration tolerance only."""
    from passivewalk.solvers import integrator as I
    x = np.array(preset.state)
    plain = walker.step(x)
    r = walker.step(x, record=400, dense=True)
    np.testing.assert_array_equal(r.state, plain.state)
    t, X, F = r.details["t"], r.details["x"], r.details["F"]
    assert len(t) == len(X) == len(F) + 1 > 20 and F.shape[1:] == (I.N_DENSE, 8)
    out = np.empty(8)
    for j in range(len(F)):
        I.dense_eval(F[j], X[j], 0.0, out, 8)
        np.testing.assert_allclose(out, X[j], rtol=0, atol=1e-14)
        I.dense_eval(F[j], X[j], 1.0, out, 8)
        np.testing.assert_allclose(out, X[j + 1], rtol=0, atol=1e-13 if j < len(F) - 1 else 1e-9)
    assert "F" not in walker.step(x, record=400).details


@pytest.mark.parametrize("index, delta, status, words", FAILURES)
def test_failure_statuses(walker, preset, index, delta, status, words):
    x = np.array(preset.state)
    x[index] += delta
    r = walker.step(x, ground_tol=np.inf)
    assert r.status == status, r.reason
    assert words in r.reason
    assert not r.success


def test_invalid_initial_states(walker, preset):
    x = np.array(preset.state)
    bad = x.copy()
    bad[2] = np.nan
    r = walker.step(bad)
    assert r.status == "invalid_state" and "not finite" in r.reason
    low = x.copy()
    low[1] += 0.1          # banked toward the swing leg: swing foot 0.036 below ground
    r = walker.step(low)
    assert r.status == "invalid_state" and "below the ground" in r.reason
    down = x.copy()
    down[4:] = -down[4:]   # time-reversed: the swing foot moves down
    r = walker.step(down)
    assert r.status == "invalid_state" and "moving up" in r.reason
    with pytest.raises(ValueError, match="8 components"):
        walker.step(x[:7])


def test_time_and_step_limits(preset):
    x = np.array(preset.state)
    r = Walker(preset.params, Options(t_max=0.5)).step(x)
    assert r.status == "no_heelstrike" and "t_max=0.5" in r.reason
    r = Walker(preset.params, Options(max_steps=5)).step(x)
    assert r.status == "max_steps" and "5" in r.reason


def test_tensile_impulse_detected(walker, preset):
    x = np.array(preset.state) + np.array([-0.122, 0.028, 0.1, -0.068, -0.011, -0.036, 0.097, -0.067])
    r = walker.step(x, ground_tol=np.inf)
    assert r.status == "tensile_impulse", r.reason
    assert r.details["normal_impulse"] < 0


def test_options_validated():
    with pytest.raises(ValueError, match="rtol"):
        Options(rtol=-1)
    with pytest.raises(ValueError, match="max_steps"):
        Options(max_steps=0)


def test_batch_equals_single_and_is_thread_independent(walker, preset):
    rng = np.random.default_rng(0)
    X = np.array(preset.state) + rng.normal(scale=0.01, size=(12, 8))
    singles = [walker.step(x, ground_tol=np.inf) for x in X]
    for threads in (1, 2):
        Xo, st, _info = walker.step_many(X, threads=threads, ground_tol=np.inf)
        assert st == [s.status for s in singles]
        for s, xo in zip(singles, Xo):
            if s.success:
                np.testing.assert_array_equal(xo, s.state)


def test_integrator_failure_is_a_status(walker, preset):
    x = np.array(preset.state)
    x[6:] = 1e8          # absurd rates: the error control cannot find a step size
    r = walker.step(x, ground_tol=np.inf)
    assert r.status == "integration_failed" and "step size underflow" in r.reason


def test_continuation_step_limit():
    from passivewalk import Walker as Wk
    from passivewalk.solvers.continuation import continue_gait
    from passivewalk.model.parameters import get_preset
    pre = get_preset("coleman2001")
    res = continue_gait(lambda q: Wk(q), pre.params, np.array(pre.state),
                        pre.params.replace(alpha=0.08), max_steps=2)
    assert res.status == "not_reached" and "step limit 2" in res.reason
    assert 0 < res.s_reached < 1


def test_outcome_does_not_depend_on_where_steps_land(gait, preset):
    """A dip below the ground inside one integrator step is still a scuff: the
    outcome is the same at tolerances 1e-12 and 1e-4 (regression: it used to be
    'ok' when the dip fell between two step ends)."""
    rng = np.random.default_rng(1)
    walkers = [Walker(preset.params, Options(rtol=t, atol=t)) for t in (1e-12, 1e-4)]
    statuses = []
    for _ in range(60):
        x = gait.state + rng.normal(scale=0.01, size=8)
        outs = [w.step(x, ground_tol=np.inf) for w in walkers]
        assert outs[0].status == outs[1].status, [o.reason for o in outs]
        if outs[0].success and outs[0].details["h0"] >= 0:   # (ground_tol=inf lets h0 < 0)
            assert outs[0].min_clearance > 0
        statuses.append(outs[0].status)
    assert "scuff" in statuses and "ok" in statuses


@pytest.mark.parametrize("h0", [1e-15, -1e-15])
def test_first_step_armed_from_the_ground(gait, p, preset, h0):
    """A foot that starts on the ground (to rounding, either sign) and barely rises
    touches down again at once: a scuff, whichever side of zero h_sw starts."""
    x = gait.state.copy()
    c = np.array([D.foot_height_rate(np.r_[x[:4], np.eye(4)[i]], p) for i in range(4)])
    x[4:] -= (c @ x[4:] - 1e-3) * c / (c @ c)          # dh_sw/dt = 1e-3 at the start
    g = np.zeros(8)
    D.foot_height_gradient(x, p, g)
    x[:4] -= (D.foot_height(x, p) - h0) * g[:4] / (g[:4] @ g[:4])
    r = Walker(preset.params).step(x)
    assert r.status == "scuff", r.reason
    assert r.period < 0.01
