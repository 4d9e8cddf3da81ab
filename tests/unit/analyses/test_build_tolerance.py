"""Build tolerance (issue 21): the worst max|λ| over relative parameter errors ≤ δ.

Toys whose worst case is known in closed form (a callable objective, and a linear
map offering the step-map interface, continued like the walker), then the walker."""

import numpy as np
import pytest

from passivewalk.analyses.robustness.tolerance import build_tolerance, free_parameters
from passivewalk.model.parameters import PARAM_NAMES, Parameters
from passivewalk.solvers.branch import MapResult
from passivewalk.solvers.continuation import continue_gait

#: a walker parameter set whose inertia tensor stays valid on the whole 1e-3 box
#: (principal moments near 0.1: the triangle inequality holds with room)
TOY = Parameters(alpha=0.05, W=0.3, R1=0.1, R2=0.0, Xcm=0.0, Ycm=0.5, Zcm=0.3,
                 Ixx=0.1, Iyy=0.1, Izz=0.1, Ixy=0.01, Ixz=0.01, Iyz=0.01)


def _r(p: Parameters, p0: Parameters, delta: float) -> np.ndarray:
    """Normalised coordinates (p/p0 − 1)/δ of the free parameters."""
    return np.array([(getattr(p, n) / getattr(p0, n) - 1.0) / delta for n in free_parameters(p0)])


def test_free_parameters_skip_alpha_and_zeros():
    assert free_parameters(TOY) == ("W", "R1", "Ycm", "Zcm", "Ixx", "Iyy", "Izz", "Ixy", "Ixz",
                                    "Iyz")
    assert "Ixz" not in free_parameters(TOY.replace(Ixz=0.0))


def test_optimiser_finds_the_closed_form_worst_case_of_a_separable_quadratic():
    """f = 0.5 + Σ a_i r_i − b_i r_i²: each coordinate peaks at clip(a_i / 2b_i, −1, 1);
    five of the ten inside the box (so no corner holds the maximum)."""
    delta = 1e-3
    a = np.array([0.01, -0.02, 0.004, -0.006, 0.03, 0.001, -0.03, 0.002, 0.05, -0.01])
    b = np.array([0.002, 0.004, 0.01, 0.01, 0.001, 0.002, 0.003, 0.004, 0.01, 0.02])
    r_star = np.clip(a / (2 * b), -1, 1)
    f_star = 0.5 + np.sum(a * r_star - b * r_star ** 2)
    assert 0 < np.sum(np.abs(r_star) < 1) < len(a)

    def objective(p):
        r = _r(p, TOY, delta)
        return float(0.5 + np.sum(a * r - b * r ** 2))

    bt = build_tolerance(TOY, None, delta, objective=objective, n_random=50, max_fun=60,
                         grad_step=1e-7)
    assert bt.status == "ok"
    assert bt.worst == pytest.approx(f_star, abs=1e-8)     # L-BFGS-B stops at ~2e-9 relative
    r_found = np.array([bt.worst_relative[n] for n in bt.free]) / delta
    assert r_found == pytest.approx(r_star, abs=2e-3)
    # the screen alone (corners only) cannot reach it: the optimiser did the work
    assert max(bt.corner_values) < f_star - 1e-4
    assert bt.nominal == pytest.approx(0.5, abs=1e-15)


class LinearToyMap:
    """x' = x* + A (x − x*) on 8 states, x* = (W, R1, Ycm, Zcm, Ixx, Iyy, Izz, Iyz) and
    A = diag(0.6·(W/W0)·(R1/R1_0), 0.5·Zcm0/Zcm, 0.3, 0.2, 0.1, 0, 0, 0): its fixed point
    moves with the parameters (continuation has work to do) and max|λ| peaks at W and
    R1 up by δ: 0.6 (1 + δ)² (the second, 0.5/(1 − δ), stays below)."""

    def __init__(self, p: Parameters):
        self.xs = np.array([p.W, p.R1, p.Ycm, p.Zcm, p.Ixx, p.Iyy, p.Izz, p.Iyz])
        self.A = np.diag([0.6 * (p.W / TOY.W) * (p.R1 / TOY.R1), 0.5 * TOY.Zcm / p.Zcm,
                          0.3, 0.2, 0.1, 0.0, 0.0, 0.0])

    def step(self, x, *, ground_tol=None):
        return MapResult(self.xs + self.A @ (np.asarray(x, float) - self.xs))

    def step_jacobian(self, x, *, ground_tol=None):
        return MapResult(self.step(x).state, jacobian=self.A.copy())


def test_step_map_toy_worst_case_in_closed_form():
    delta = 1e-3
    bt = build_tolerance(TOY, np.zeros(8), delta, make_model=LinearToyMap, n_random=40)
    assert bt.status == "ok", bt.reason
    assert bt.nominal == pytest.approx(0.6, abs=1e-12)
    assert bt.worst == pytest.approx(0.6 * (1 + delta) ** 2, abs=1e-12)
    assert bt.worst_relative["W"] == pytest.approx(delta, rel=1e-9)
    assert bt.worst_relative["R1"] == pytest.approx(delta, rel=1e-9)
    assert bt.n_lost == 0 and bt.n_random == 40


def test_zero_parameters_stay_fixed_and_alpha_is_never_changed():
    seen = []
    base = TOY.replace(Ixz=0.0)

    def objective(p):
        seen.append(p)
        return 0.5 + (p.W / base.W - 1.0)

    bt = build_tolerance(base, None, 1e-2, objective=objective, n_random=30)
    assert len(seen) > 30
    assert {(p.R2, p.Xcm, p.Ixz, p.alpha) for p in seen} == {(0.0, 0.0, 0.0, base.alpha)}
    assert bt.worst == pytest.approx(0.5 + 1e-2, rel=1e-12)
    assert "Ixz" not in bt.worst_relative


def test_lost_gaits_are_counted_not_raised():
    def objective(p):
        return float("nan") if p.W > TOY.W else 0.5 - (p.R1 / TOY.R1 - 1.0)

    bt = build_tolerance(TOY, None, 1e-3, objective=objective, n_random=40)
    assert bt.status == "gait_lost" and bt.n_lost > 0 and "lost" in bt.reason
    assert bt.worst == pytest.approx(0.5 + 1e-3, rel=1e-12)
    assert np.isfinite(bt.random_median)


def test_delta_zero_gives_the_nominal(walker, gait, preset):
    bt = build_tolerance(preset.params, gait.state, 0.0, n_random=20)
    assert bt.status == "ok"
    assert bt.worst == bt.nominal == bt.random_median == gait.max_abs_eigenvalue
    assert bt.worst_params == preset.params.as_dict()


@pytest.mark.slow
def test_walker_worst_case_bounds_every_corner_and_is_reproducible(preset, gait):
    delta = 1e-3
    bt = build_tolerance(preset.params, gait.state, delta, n_random=60, seed=3)
    assert bt.status == "ok", bt.reason
    assert bt.free == ("W", "R1", "Ycm", "Zcm", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
    assert bt.n_random == 60 and len(bt.corner_values) == 60
    assert bt.n_invalid > 0          # half the inertia corners break the triangle inequality
    assert bt.nominal == pytest.approx(gait.max_abs_eigenvalue, abs=1e-10)
    assert bt.worst >= max(bt.corner_values) >= bt.random_median
    assert bt.worst > bt.nominal
    # the worst point is a valid walker inside the box, with R2, Xcm and alpha unchanged
    worst = Parameters(**bt.worst_params)
    assert all(abs(v) <= delta * (1 + 1e-12) for v in bt.worst_relative.values())
    assert (worst.R2, worst.Xcm, worst.alpha) == (0.0, 0.0, preset.params.alpha)
    # an independent continuation to that point gives the same max|lambda|
    from passivewalk.solvers.stepmap import Walker
    c = continue_gait(Walker, preset.params, gait.state, worst, max_rel_step=1e-4)
    assert c.success
    assert c.fixed_point.max_abs_eigenvalue == pytest.approx(bt.worst, abs=1e-9)
    assert set(worst.as_dict()) == set(PARAM_NAMES)
