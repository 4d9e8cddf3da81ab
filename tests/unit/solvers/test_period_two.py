"""Period-2 gaits: P o P (``Iterated(model, 2)``), its Jacobian and its Newton solve.

The CI study never takes this path (its branch stops before any period doubling).
Expected values come from independent routes: the composition is checked by
calling the step map twice, the Jacobian against the chain rule (toy map, exact)
and against central differences of P o P (walker), the period and clearance
against the two single steps.  The walker's limping gait is at W = 0.18 on the
period-2 branch born at the period doubling W = 0.160616 (docs/branches.md);
its two steps last 0.968 and 1.107 (scuffing: ``allow_scuff``).
"""

from __future__ import annotations

import numpy as np
import pytest

from passivewalk import Walker, get_preset
from passivewalk.solvers.branch import Iterated, period_two_problem
from passivewalk.solvers.branchcore import BranchProblem, MapResult, Point
from passivewalk.solvers.fixedpoint import find_fixed_point
from passivewalk.solvers.stepmap import Options
from toy_maps import FoldMap, Henon

#: A guess of the limping gait at W = 0.18 (the period-2 branch point at W = 0.1778).
GUESS_W018 = np.array([-0.06257733769, 0.01819077538, -0.13101102828, 3.42935249229,
                       -0.12317207122, 0.01042160102, 0.50748243577, -0.34574288558])


def _fd(fun, x, h):
    x = np.asarray(x, float)
    cols = []
    for j in range(x.size):
        e = np.zeros(x.size)
        e[j] = h
        cols.append((fun(x + e) - fun(x - e)) / (2 * h))
    return np.array(cols).T


def test_iterated_jacobian_is_the_chain_rule_product():
    """J(P o P)(x0) = J(x1) J(x0), x1 = P(x0): the later step's Jacobian on the left."""
    m = Henon(1.2)
    x0 = np.array([0.3, -0.2])
    x1 = m.step(x0).state
    J0, J1 = m.step_jacobian(x0).jacobian, m.step_jacobian(x1).jacobian
    r = Iterated(m, 2).step_jacobian(x0)
    assert r.success
    np.testing.assert_allclose(r.state, m.step(x1).state, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.jacobian, J1 @ J0, rtol=0, atol=1e-14)
    fd = _fd(lambda x: m.step(m.step(x).state).state, x0, 1e-6)
    np.testing.assert_allclose(r.jacobian, fd, rtol=0, atol=1e-8)
    # the test can fail: the other order is a different matrix here
    assert np.max(np.abs(J0 @ J1 - J1 @ J0)) > 0.1
    # k = 3 as well, and k = 1 is the map itself
    x2 = m.step(x1).state
    J2 = m.step_jacobian(x2).jacobian
    np.testing.assert_allclose(Iterated(m, 3).step_jacobian(x0).jacobian, J2 @ J1 @ J0,
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(Iterated(m, 1).step_jacobian(x0).jacobian, J0, atol=0)
    with pytest.raises(ValueError):
        Iterated(m, 0)


def test_iterated_failure_names_the_step():
    m = FoldMap(0.5, fail_above=0.4)
    r = Iterated(m, 2).step(np.array([0.1, 0.0]))
    assert r.status == "fell" and r.reason.startswith("step 1 of 2:")


class _FailsSecond:
    """Succeeds from x[0] < 1, fails from x[0] >= 1 (the first step lands at x + 1)."""

    def step(self, x, *, ground_tol=None):
        if x[0] >= 1:
            return MapResult(np.asarray(x, float), status="fell", reason="too far")
        return MapResult(np.asarray(x, float) + 1.0, period=0.5, min_clearance=0.2)

    step_jacobian = step


def test_iterated_second_step_failure_and_sums():
    r = Iterated(_FailsSecond(), 2).step(np.array([0.5]))
    assert r.status == "fell" and r.reason == "step 2 of 2: too far"
    assert np.isnan(r.period)
    ok = Iterated(_FailsSecond(), 2).step(np.array([-1.5]))
    assert ok.success and ok.period == 1.0 and ok.min_clearance == 0.2
    np.testing.assert_array_equal(ok.state, [0.5])


@pytest.fixture(scope="module")
def limp():
    """The walker at W = 0.18 and its period-2 gait (Newton on P o P)."""
    w = Walker(get_preset("coleman2001").params.replace(W=0.18), Options(allow_scuff=True))
    fp = find_fixed_point(Iterated(w, 2), GUESS_W018)
    assert fp.success, fp.reason
    return w, fp


def test_period_two_gait_is_a_fixed_point_of_two_steps(limp):
    w, fp = limp
    r1 = w.step(fp.state, ground_tol=np.inf)
    r2 = w.step(r1.state, ground_tol=np.inf)
    assert r1.success and r2.success
    assert np.max(np.abs(r2.state - fp.state)) < 1e-11        # P(P(x)) = x
    assert np.max(np.abs(r1.state - fp.state)) > 0.1           # not P(x) = x: it limps
    assert fp.period == pytest.approx(r1.period + r2.period, abs=1e-12)
    assert abs(r1.period - r2.period) > 0.1                     # two different steps
    assert fp.min_clearance == min(r1.min_clearance, r2.min_clearance)
    assert fp.min_normal_force == min(r1.min_normal_force, r2.min_normal_force)
    # the other step of the limp is the other fixed point of P o P, with the same
    # multipliers (J0 J1 and J1 J0 are similar)
    fp2 = find_fixed_point(Iterated(w, 2), r1.state)
    assert fp2.success and fp2.iterations <= 1
    np.testing.assert_allclose(np.abs(fp2.eigenvalues[:7]), np.abs(fp.eigenvalues[:7]),
                               rtol=1e-7)


def test_period_two_jacobian_matches_differences_of_two_steps(limp):
    w, fp = limp

    def pp(x):
        r1 = w.step(x, ground_tol=np.inf)
        r2 = w.step(r1.state, ground_tol=np.inf)
        assert r1.success and r2.success
        return r2.state

    J = Iterated(w, 2).step_jacobian(fp.state, ground_tol=np.inf).jacobian
    fd = _fd(pp, fp.state, 1e-5)
    scale = np.max(np.abs(J))
    assert np.max(np.abs(J - fd)) < 1e-6 * scale
    # the product in the wrong order is far off: the check can fail
    J0 = w.step_jacobian(fp.state, ground_tol=np.inf).jacobian
    J1 = w.step_jacobian(w.step(fp.state, ground_tol=np.inf).state, ground_tol=np.inf).jacobian
    assert np.max(np.abs(J0 @ J1 - fd)) > 1e-2 * scale
    # its eigenvalues are the returned ones: one unstable real multiplier
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(fd)))[::-1][:7],
                               np.abs(fp.eigenvalues[:7]), rtol=1e-5, atol=1e-7)
    assert fp.eigenvalues[0].imag == 0 and abs(fp.eigenvalues[0]) > 1


def test_newton_on_period_two_converges_quadratically(limp):
    """From 1e-4 off the limping gait, Newton with the exact P o P Jacobian converges
    in a few iterations (4 measured, chord steps included); with the Jacobians
    multiplied in the wrong order the line search fails from the same starts."""
    w, fp = limp
    rng = np.random.default_rng(0)
    for _ in range(2):
        x0 = fp.state + 1e-4 * rng.standard_normal(8)
        x0[3] = fp.state[3]
        again = find_fixed_point(Iterated(w, 2), x0)
        assert again.success, again.reason
        assert again.iterations <= 5, again.reason
        assert np.max(np.abs(again.state - fp.state)) < 1e-9


def _point(x, p):
    return Point(X=np.array([*x, p]), t=np.zeros(3), s=1.0, result=None,
                 jacobian=np.eye(2), Pp=np.zeros(2), residual=0.0, iterations=0)


def test_period_two_branch_stops_at_period_one_gaits_and_at_its_origin():
    base = BranchProblem(FoldMap, 2, "mu", n_trivial=1)
    origin = np.array([1.0, 0.0, 1.0])               # the period doubling (x, y, mu)
    p2 = period_two_problem(base, 1e-7, origins=[origin], radius=1e-2)
    assert p2.steps_per_period == 2 and isinstance(p2.make_model(1.2), Iterated)
    # a period-1 gait (x = sqrt(mu)): the branch ends there, saying so
    mu = 1.44
    why = p2.stop(_point([1.2, 0.0], mu), _point([1.2, 0.0], mu))
    assert why is not None and "rejoined a period-1 gait" in why
    # a period-2 point far from the origin: continue
    x = 1 + np.sqrt(0.3)
    assert p2.stop(_point([x, 0.0], 1.3), _point([x + 1e-3, 0.0], 1.3)) is None
    # a step passing by the origin (closest approach 5e-3 < radius): end there
    a, b = _point([0.995, 0.0], 0.995), _point([1.005, 0.0], 0.995)
    why = p2.stop(a, b)
    assert why is not None and "period-doubling point mu=1" in why
    # ... but not one passing 0.05 away
    assert p2.stop(_point([0.995, 0.0], 0.95), _point([1.005, 0.0], 0.95)) is None
    # near the start of the branch (arclength < 10 radius) the origin is not checked
    a.s = b.s = 0.05
    assert p2.stop(a, b) is None
