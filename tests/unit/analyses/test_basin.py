"""Basin probes: the section constraint, outcome classification, slices, rays, decay."""

import numpy as np
import pandas as pd
import pytest

from passivewalk.analyses.basin import (OUTCOMES, STATE_NAMES, branch_of, classify_states,
                               default_conv_tol, first_exit, gait_scales, perturbation_decay,
                               project_many, project_to_section, ray_radii, slice_grid,
                               slice_summary)
from passivewalk.model.dynamics import foot_height, foot_height_rate
from passivewalk.solvers.stepmap import Walker


@pytest.fixture(scope="module")
def params(preset):
    return preset.params


@pytest.fixture(scope="module")
def xs(gait):
    return gait.state


def test_fixed_point_is_on_the_section(params, p, xs):
    sp = project_to_section(xs, params)
    assert sp.valid, sp.reason
    assert np.allclose(sp.state, xs, atol=1e-12, rtol=0)
    assert abs(sp.h_sw) < 1e-12 and sp.hdot_sw > 0 and sp.normal_force > 0
    assert branch_of(xs, params) == 1          # the legs-spread root of h_sw(theta_sw)


@pytest.mark.parametrize("k,dv", [(1, 0.005), (2, -0.02), (0, 0.1), (6, 0.05)])
def test_projection_solves_theta_sw_only(params, p, xs, k, dv):
    x = xs.copy()
    x[k] += dv
    sp = project_to_section(x, params)
    assert sp.valid, sp.reason
    assert abs(foot_height(sp.state, p)) < 1e-12
    assert foot_height_rate(sp.state, p) > 0
    keep = [i for i in range(8) if i != 3]
    assert np.array_equal(sp.state[keep], x[keep])
    # the gait's branch: the solved theta_sw stays near the fixed point's, not the
    # other root (legs nearly parallel, theta_sw ~ 3.17)
    assert abs(sp.state[3] - xs[3]) < 0.1


def test_projection_other_solve_for(params, p, xs):
    x = xs.copy()
    x[3] += 0.01
    sp = project_to_section(x, params, solve_for="theta_st", branch=branch_of(xs, params, 2))
    assert sp.valid, sp.reason
    assert abs(foot_height(sp.state, p)) < 1e-12
    assert sp.state[3] == x[3] and sp.state[2] != x[2]
    with pytest.raises(ValueError):
        project_to_section(x, params, solve_for="dpsi")


@pytest.mark.parametrize("k,dv,words", [
    (6, -0.6, "not moving up"),          # stance pitch rate reversed: foot going down
    (1, 1.0, "no root"),                 # banked so far the swing foot cannot touch
    (1, 2.0, "pi/2"),                    # banked beyond 90 degrees
])
def test_impossible_perturbations_are_invalid(params, xs, k, dv, words):
    x = xs.copy()
    x[k] += dv
    sp = project_to_section(x, params)
    assert not sp.valid
    assert words in sp.reason


def test_outcome_classification_constructed_cases(params, xs):
    """A tiny perturbation converges, a huge one falls, an impossible one is invalid."""
    deltas = {"tiny": (1, 1e-4), "huge": (4, 0.5), "impossible": (6, -0.6)}
    X = np.tile(xs, (3, 1))
    for i, (k, dv) in enumerate(deltas.values()):
        X[i, k] += dv
    Xp, valid, reasons = project_many(X, params, branch=1)
    assert list(valid) == [True, True, False]
    tol = default_conv_tol(xs, params)
    t = classify_states(Xp, params, xs, n_steps=80, conv_tol=tol, valid=valid, reasons=reasons)
    assert list(t["outcome"].astype(str)) == ["converged", "fell", "invalid"]
    assert 1 <= t["steps"][0] <= 80 and t["final_dist"][0] < tol
    assert t["status"][1] not in ("converged", "walking", "invalid_state")
    assert t["reason"][1].startswith("step ") and len(t["reason"][1]) > 10
    assert "not moving up" in t["reason"][2]
    # too few steps to converge: still walking
    w = classify_states(Xp[:1], params, xs, n_steps=3, conv_tol=tol)
    assert w["outcome"].astype(str)[0] == "walking" and w["steps"][0] == 3


def test_default_conv_tol_and_scales(params, p, xs):
    """Scales = half the range of each state component over a step, against the extrema
    of a scipy DOP853 trajectory (dense output, bounded minimiser); the documented values
    (docstrings of gait_scales and default_conv_tol) must hold too."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import minimize_scalar
    from passivewalk.model import dynamics as Dyn
    T = Walker(params).step(xs).period
    sol = solve_ivp(lambda t, x: Dyn.rhs_py(x, p), (0, T), xs, method="DOP853",
                    rtol=1e-12, atol=1e-12, dense_output=True)
    ts = np.linspace(0, T, 801)
    X = sol.sol(ts)
    half = np.empty(8)
    for k in range(8):
        ext = []
        for sign in (1, -1):
            i = int(np.argmin(sign * X[k]))
            lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
            r = minimize_scalar(lambda t: sign * sol.sol(t)[k], bounds=(lo, hi),
                                method="bounded", options={"xatol": 1e-10})
            ext.append(sign * min(r.fun, sign * X[k, i]))
        half[k] = 0.5 * (ext[1] - ext[0])
    sc = gait_scales(xs, params)
    assert sc.shape == (8,)
    # the code reads the extrema off the recorded integrator steps (~33 per step), so
    # it is close to, never above, the true half range: measured up to 2.1e-3 low
    # (dpsi).  A factor (full range, missing 1/2) or a wrong component fails by >> 5e-3.
    np.testing.assert_allclose(sc, half, rtol=5e-3)
    assert np.all(sc <= half * (1 + 1e-9))
    documented = [0.099, 0.014, 0.147, 0.294, 0.17, 0.057, 0.47, 0.50]
    np.testing.assert_allclose(sc, documented, rtol=0.02)
    tol = default_conv_tol(xs, params)
    assert tol == pytest.approx(1e-2 * np.delete(half, 3).min(), rel=2e-3)
    assert tol == pytest.approx(1.4e-4, rel=0.01)


@pytest.fixture(scope="module")
def small_slice(params, xs):
    return slice_grid(xs, params, "psi", (-0.03, 0.03), 5, "dpsi", (-0.03, 0.03), 5,
                      n_steps=80, threads=1)


def test_slice_table(small_slice):
    t = small_slice.table
    assert len(t) == 25
    for c in ("i_a", "i_b", "coord_a", "coord_b", "delta_a", "delta_b", "value_a", "value_b",
              "outcome", "status", "reason", "steps", "final_dist",
              *[f"x0_{n}" for n in STATE_NAMES]):
        assert c in t.columns, c
    assert set(t["outcome"].astype(str)) <= set(OUTCOMES)
    centre = t[(t.i_a == 2) & (t.i_b == 2)].iloc[0]
    assert centre["outcome"] == "converged" and centre["steps"] == 1
    corner = t[(t.i_a == 4) & (t.i_b == 4)].iloc[0]
    assert corner["outcome"] == "fell"
    s = small_slice.summary
    assert s == slice_summary(t)
    assert sum(s[f"n_{o}"] for o in OUTCOMES) == 25
    assert 0 < s["converged_fraction"] < 1


def test_slice_independent_of_threads(params, xs, small_slice):
    again = slice_grid(xs, params, "psi", (-0.03, 0.03), 5, "dpsi", (-0.03, 0.03), 5,
                       n_steps=80, threads=2)
    cols = ["outcome", "status", "reason", "steps", "final_dist"]
    pd.testing.assert_frame_equal(again.table[cols], small_slice.table[cols])


def test_slice_argument_checks(params, xs):
    with pytest.raises(ValueError, match="solved"):
        slice_grid(xs, params, "theta_sw", (-0.01, 0.01), 3, "psi", (-0.01, 0.01), 3)
    with pytest.raises(ValueError, match="differ"):
        slice_grid(xs, params, "psi", (-0.01, 0.01), 3, "psi", (-0.01, 0.01), 3)
    with pytest.raises(ValueError, match="unknown coordinate"):
        slice_grid(xs, params, "yaw", (-0.01, 0.01), 3, "psi", (-0.01, 0.01), 3)


def test_first_exit_logic():
    r = np.array([0.1, 0.2, 0.3, 0.4])
    conv = np.array([[True, True, False, False],     # exits between 0.2 and 0.3
                     [True, True, True, True],       # censored
                     [False, False, False, False],   # exits before the first sample
                     [True, False, True, False]])    # not star-shaped
    lo, hi, star, outer, jf = first_exit(conv, r)
    assert list(lo) == [0.2, 0.0, 0.0, 0.1]
    assert list(hi) == [0.3, np.inf, 0.1, 0.2]
    assert list(star) == [True, True, True, False]
    assert list(outer) == [0.2, 0.4, 0.0, 0.3]
    assert list(jf) == [2, -1, 0, 1]


def test_rays_small_and_reproducible(params, xs):
    kw = dict(k=3, seed=7, r_max=0.6, n_samples=4, n_bisect=2, n_steps=80, threads=1)
    a = ray_radii(xs, params, **kw)
    rays = a.rays
    assert len(rays) == 3
    assert np.all((rays["radius"] > 0) & (rays["radius"] <= 0.6))
    bounded = ~rays["censored"]
    assert np.all(rays.loc[bounded, "radius_hi"] > rays.loc[bounded, "radius"])
    assert np.all(rays.loc[bounded, "radius_hi"] - rays.loc[bounded, "radius"] <= 0.15 / 4 + 1e-12)
    D = rays[[f"d_{n}" for n in STATE_NAMES]].to_numpy()
    assert np.allclose(np.linalg.norm(D, axis=1), 1) and np.all(D[:, 3] == 0)
    assert set(a.samples["phase"]) <= {"sample", "bisect"}
    assert a.summary["k"] == 3
    # same seed, same rays; a batch with ray_offset continues the same sequence
    b = ray_radii(xs, params, **{**kw, "k": 1, "threads": 2}, ray_offset=2)
    assert b.rays["ray"].iloc[0] == 2
    pd.testing.assert_frame_equal(b.rays.reset_index(drop=True),
                                  a.rays.iloc[2:].reset_index(drop=True))


def test_perturbation_decay(params, xs, gait):
    d = perturbation_decay(xs, params, {"psi": 0.002}, n_steps=50)
    assert len(d) == 51 and (d["status"].iloc[1:] == "ok").all()
    assert d["dist_max"].iloc[-1] < 0.05 * d["dist_max"].iloc[0]
    # the late decay rate is that of the largest eigenvalue, within the
    # oscillation of the complex pair
    rate = (d["dist_max"].iloc[50] / d["dist_max"].iloc[20]) ** (1 / 30)
    assert abs(rate - gait.max_abs_eigenvalue) < 0.06
    with pytest.raises(ValueError, match="section"):
        perturbation_decay(xs, params, {"dtheta_st": -0.6})
