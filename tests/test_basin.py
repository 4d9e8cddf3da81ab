"""Basin probes: the section constraint, outcome classification, slices, rays, decay."""

import numpy as np
import pandas as pd
import pytest

from passivewalk.analyses.basin import (OUTCOMES, STATE_NAMES, branch_of, classify_states,
                               default_conv_tol, first_exit, gait_scales, perturbation_decay,
                               project_many, project_to_section, ray_radii, slice_grid,
                               slice_summary)
from passivewalk.model.dynamics import foot_height, foot_height_rate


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


def test_default_conv_tol_and_scales(params, xs):
    sc = gait_scales(xs, params)
    assert sc.shape == (8,) and np.all(sc > 0)
    assert 0.005 < sc[1] < 0.03          # psi swings by about +-0.014 over a step
    assert default_conv_tol(xs, params) == pytest.approx(1e-2 * np.delete(sc, 3).min())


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
