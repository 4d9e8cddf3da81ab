"""Every guard of the fixed-point and branch solvers shown rejecting, on small maps
whose answers are known exactly (the walker's study never trips most of them).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from passivewalk.solvers.bifurcation import locate_zero
from passivewalk.solvers.branch import BranchProblem, BranchSettings, continue_branch
from passivewalk.solvers.branchcore import MapResult, _evaluate, _Fail
from passivewalk.solvers.fixedpoint import FixedPointResult, find_fixed_point
from toy_maps import DelayedLogistic, FoldMap


@pytest.mark.parametrize("kw,words", [
    ({"ds_min": 0.0}, "ds_min"), ({"ds_min": 0.02, "ds0": 0.01}, "ds_min"),
    ({"ds0": 0.1, "ds_max": 0.05}, "ds0"), ({"max_points": 0}, "max_points"),
    ({"directions": (2,)}, "directions"), ({"directions": ()}, "directions"),
])
def test_branch_settings_reject(kw, words):
    with pytest.raises(ValueError, match=words):
        BranchSettings(**kw)


def test_branch_settings_accept_the_edges():
    s = BranchSettings(ds_min=0.01, ds0=0.01, ds_max=0.01, max_points=1, directions=(-1,))
    assert s.max_points == 1 and s.directions == (-1,)


def test_missing_structural_zero_eigenvalue_is_a_lost_seed():
    # the delayed logistic map has no zero eigenvalue: claiming one must be refused
    pr = BranchProblem(DelayedLogistic, 2, "mu", n_trivial=1)
    res = continue_branch(pr, [0.4, 0.4], 1 / 0.6, BranchSettings(max_points=5))
    assert res.points == [] and [e["type"] for e in res.events] == ["lost"]
    assert "trivial_eigenvalue" in res.events[0]["reason"]
    assert "structural zero eigenvalue not found" in res.events[0]["reason"]


class _OnlyAt:
    """FoldMap defined only for mu in [lo, hi] (ValueError elsewhere, as a
    ParameterError would be)."""

    def __init__(self, lo, hi):
        self.lo, self.hi = lo, hi

    def __call__(self, mu):
        if not self.lo <= mu <= self.hi:
            raise ValueError(f"mu={mu} outside [{self.lo}, {self.hi}]")
        return FoldMap(mu)


@pytest.mark.parametrize("lo,hi", [(0.0, 1.0), (0.25, 1.0), (0.0, 0.25)])
def test_parameter_derivative_central_or_one_sided(lo, hi):
    # P(x, mu) = x + mu - x^2 + 0.3 y: dP/dmu = (1, 0) exactly, whichever side is used
    pr = BranchProblem(_OnlyAt(lo, hi), 2, "mu", n_trivial=1)
    r, J, Pp = _evaluate(pr, np.array([0.5, 0.0]), 0.25)
    np.testing.assert_allclose(Pp, [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(J, [[0.0, 0.3], [0.0, 0.0]], atol=0)


def test_parameter_derivative_fails_when_both_sides_fail():
    pr = BranchProblem(_OnlyAt(0.25, 0.25), 2, "mu", n_trivial=1)
    with pytest.raises(_Fail) as exc:
        _evaluate(pr, np.array([0.5, 0.0]), 0.25)
    assert exc.value.status == "parameter_derivative_failed"
    res = continue_branch(pr, [0.5, 0.0], 0.25, BranchSettings(max_points=5))
    assert [e["type"] for e in res.events] == ["lost"]
    assert "fails on both sides of mu=0.25" in res.events[0]["reason"]


def test_invalid_parameter_at_the_seed_is_a_lost_seed():
    pr = BranchProblem(_OnlyAt(0.5, 1.0), 2, "mu", n_trivial=1)
    res = continue_branch(pr, [0.5, 0.0], 0.25, BranchSettings(max_points=5))
    assert [e["type"] for e in res.events] == ["lost"]
    assert "invalid_parameters" in res.events[0]["reason"]


class _Linear8:
    """P(x) = A x + c on R^8 (the step-map interface); optional failing Jacobian."""

    def __init__(self, A, c, jac_fails=False):
        self.A, self.c, self.jac_fails = np.asarray(A, float), np.asarray(c, float), jac_fails
        self.calls = 0

    def step(self, x, *, ground_tol=None):
        return MapResult(self.A @ np.asarray(x, float) + self.c)

    def step_jacobian(self, x, *, ground_tol=None):
        self.calls += 1
        if self.jac_fails:
            return MapResult(self.step(x).state, status="integration_failed", reason="no Jacobian")
        return MapResult(self.step(x).state, jacobian=self.A.copy())


def test_singular_newton_matrix_is_a_status():
    m = _Linear8(np.eye(8), np.full(8, 0.1))        # J - I = 0: no fixed point
    fp = find_fixed_point(m, np.zeros(8))
    assert fp.status == "not_converged" and "singular Newton matrix" in fp.reason
    assert not fp.success and not fp.stable


def test_linear_map_fixed_point_in_one_newton_step():
    A = np.diag([0.5, -0.3, 0.2, 0.1, 0.0, 0.4, -0.6, 0.7])
    c = np.arange(8) / 10
    fp = find_fixed_point(_Linear8(A, c), np.ones(8))
    want = np.linalg.solve(np.eye(8) - A, c)
    assert fp.success and fp.iterations == 1
    np.testing.assert_allclose(fp.state, want, atol=1e-14)
    np.testing.assert_allclose(np.abs(fp.eigenvalues), np.sort(np.abs(np.diag(A)))[::-1],
                               atol=1e-15)


def test_iteration_limit_is_a_status():
    class Cubic(_Linear8):                      # P(x) = x - 0.5 x^3: slow (linear) Newton
        def step(self, x, *, ground_tol=None):
            x = np.asarray(x, float)
            return MapResult(x - 0.5 * x ** 3)

        def step_jacobian(self, x, *, ground_tol=None):
            x = np.asarray(x, float)
            return MapResult(self.step(x).state, jacobian=np.diag(1 - 1.5 * x ** 2))

    fp = find_fixed_point(Cubic(np.eye(8), 0), np.full(8, 0.5), max_iter=3)
    assert fp.status == "not_converged" and fp.iterations == 3
    assert "did not converge in 3 iterations" in fp.reason


def test_jacobian_failure_at_the_fixed_point_is_a_status():
    A = np.diag(np.linspace(0.1, 0.8, 8))
    m = _Linear8(A, np.ones(8), jac_fails=True)
    fp = find_fixed_point(m, np.zeros(8), jacobian_guess=A)   # chord steps need no Jacobian
    assert fp.status == "integration_failed"
    assert fp.reason.startswith("Jacobian at the fixed point failed")
    fp = find_fixed_point(m, np.zeros(8))
    assert fp.status == "integration_failed" and "iteration 0" in fp.reason


def test_unknown_jacobian_method_raises():
    with pytest.raises(ValueError, match="'exact' or 'fd'"):
        find_fixed_point(_Linear8(np.eye(8) * 0.5, 0), np.zeros(8), jacobian="secant")


def _fp(**kw):
    base = dict(state=np.zeros(8), period=1.0, jacobian=None,
                eigenvalues=np.array([0.9, 0.5] + [0.0] * 6, complex), residual=0.0,
                iterations=1, status="ok", reason="", min_clearance=0.01, min_normal_force=0.5)
    base.update(kw)
    return FixedPointResult(**base)


@pytest.mark.parametrize("kw,stable", [
    ({}, True), ({"eigenvalues": np.array([1.0] + [0.0] * 7, complex)}, False),
    ({"min_clearance": 0.0}, False), ({"min_normal_force": 0.0}, False),
    ({"status": "not_converged"}, False),
])
def test_stable_rejects_each_condition(kw, stable):
    assert _fp(**kw).stable is stable


def test_stable_prefers_the_located_normal_force():
    loc = type("M", (), {"min_normal_force": -1e-4})()
    assert _fp(metrics=loc).stable is False
    loc.min_normal_force = 0.3
    assert _fp(min_normal_force=-1.0, metrics=loc).stable is True


def test_locate_zero_rejects_and_accepts():
    z = locate_zero(lambda s: s - 0.3, 0.0, 1.0)
    assert z.success and z.sigma == pytest.approx(0.3, abs=1e-13)
    assert not locate_zero(lambda s: s + 1.0, 0.0, 1.0).success          # no sign change
    nf = locate_zero(lambda s: math.nan if s > 0.5 else s - 0.7, 0.0, 1.0)
    assert not nf.success and "not finite" in nf.reason

    def boom(s):
        raise RuntimeError("trial point failed")

    assert locate_zero(boom, 0.0, 1.0).reason == "trial point failed"
    assert locate_zero(lambda s: s, 0.0, 1.0).reason == "zero at the bracket's start"
    assert locate_zero(lambda s: s - 1.0, 0.0, 1.0).sigma == 1.0
