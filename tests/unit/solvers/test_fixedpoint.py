"""Fixed points, Jacobians and continuation: the paper's numbers and the checks behind them."""

import numpy as np
import pytest

from passivewalk import Options, Walker, find_fixed_point, solve_gait
from passivewalk.solvers.fixedpoint import fd_jacobian, sorted_eigenvalues
from passivewalk.solvers.stepmap import N_STEP_INFO, _step_jac_core


def test_paper_gait_reproduced(gait, preset):
    assert gait.status == "ok"
    assert np.max(np.abs(gait.state - np.array(preset.state))) <= 5e-5
    assert abs(gait.period - preset.period) <= 2e-5
    assert abs(gait.max_abs_eigenvalue - preset.max_abs_eigenvalue) <= 1e-6
    assert gait.residual <= 1e-10
    assert gait.min_clearance > 0 and gait.min_normal_force > 0
    assert gait.stable


def test_zero_eigenvalue_present(gait):
    mods = np.abs(gait.eigenvalues)
    assert np.all(np.diff(mods) <= 1e-12)           # sorted, largest first
    assert mods[-1] < 1e-12                          # images lie on h_sw = 0
    assert mods[-2] > 1e-2                           # and only one is zero


def test_exact_and_fd_jacobians_agree(walker, gait):
    Jfd, _ = fd_jacobian(walker, gait.state, h=1e-5)
    np.testing.assert_allclose(gait.jacobian, Jfd, rtol=0, atol=2e-6)
    lam_fd = np.abs(sorted_eigenvalues(Jfd)[0])
    assert abs(lam_fd - gait.max_abs_eigenvalue) <= 3e-8


def test_fd_step_convergence(walker, gait):
    """Central differences converge like h^2 to the exact value (the basis of DEFAULT_FD_STEP)."""
    errs = {}
    for h in (1e-3, 1e-4, 1e-5):
        J, _ = fd_jacobian(walker, gait.state, h=h)
        errs[h] = abs(np.abs(sorted_eigenvalues(J)[0]) - gait.max_abs_eigenvalue)
    assert 30 < errs[1e-3] / errs[1e-4] < 300
    assert errs[1e-5] < errs[1e-4] < errs[1e-3]
    assert errs[1e-5] < 3e-8


def test_saltation_term_matters(walker, gait, p):
    """Without the event-time correction the Jacobian is wrong: this test fails if it is dropped."""
    o = walker.options
    args = (o.rtol, o.atol, o.t_max, o.max_steps, o.hip_min, np.inf)
    Js = {}
    for salt in (True, False):
        xo, J, info = np.empty(8), np.empty((8, 8)), np.empty(N_STEP_INFO)
        assert _step_jac_core(gait.state, p, *args, xo, J, info, 1, salt) == 0
        Js[salt] = J
    Jfd, _ = fd_jacobian(walker, gait.state, h=1e-5)
    assert np.max(np.abs(Js[True] - Jfd)) < 2e-6
    assert np.max(np.abs(Js[False] - Jfd)) > 1e-2


def test_eigenvalue_converges_with_tolerance(preset, gait):
    lam = {}
    for tol in (1e-12, 1e-13):
        fp = find_fixed_point(Walker(preset.params, Options(rtol=tol, atol=tol)), gait.state)
        assert fp.success
        lam[tol] = fp.max_abs_eigenvalue
    assert abs(lam[1e-12] - lam[1e-13]) <= 1e-11


def test_fd_method_end_to_end(walker, preset, gait):
    fp = find_fixed_point(walker, np.array(preset.state), jacobian="fd")
    assert fp.success and fp.jacobian_method == "fd"
    np.testing.assert_allclose(fp.state, gait.state, atol=1e-10)
    assert abs(fp.max_abs_eigenvalue - gait.max_abs_eigenvalue) <= 3e-8


def test_bad_guess_is_a_status(walker, preset):
    x = np.array(preset.state)
    x[5] += 0.5
    fp = find_fixed_point(walker, x)
    assert fp.status != "ok" and fp.reason
    fp = find_fixed_point(walker, np.full(8, np.nan))
    assert fp.status == "invalid_state"
    with pytest.raises(ValueError, match="jacobian method"):
        find_fixed_point(walker, np.array(preset.state), jacobian="magic")


@pytest.mark.parametrize("changes", [{"alpha": 0.074}, {"W": 0.35}, {"R1": 0.13},
                                     {"Zcm": 0.3137 * 1.03}, {"alpha": 0.068, "Ycm": 0.68}])
def test_continuation_reaches_nearby_parameters(changes):
    sol = solve_gait("coleman2001", changes)
    assert sol.status == "ok", sol.reason
    fp = sol.fixed_point
    assert fp.residual <= 1e-10
    for k, v in changes.items():
        assert getattr(sol.params, k) == v
    # the gait really is periodic at the new parameters (checked from scratch)
    r = Walker(sol.params).step(fp.state)
    assert np.max(np.abs(r.state - fp.state)) <= 1e-10
    assert sol.continuation.steps >= 1


def test_lost_branch_is_not_reached():
    sol = solve_gait("coleman2001", {"alpha": 0.5})
    assert sol.status == "not_reached"
    assert "continuation stopped" in sol.reason
    assert 0 < sol.continuation.s_reached < 1


def test_returned_jacobian_is_the_one_at_the_fixed_point(walker, gait):
    """Newton reuses (chord) Jacobians; the one returned, and its eigenvalues, must be
    evaluated at the final iterate itself, not at an earlier one."""
    r = walker.step_jacobian(gait.state, ground_tol=np.inf)
    np.testing.assert_allclose(gait.jacobian, r.jacobian, rtol=0, atol=1e-13)
    np.testing.assert_allclose(gait.eigenvalues, sorted_eigenvalues(r.jacobian), rtol=0,
                               atol=1e-12)


class _Atan:
    """Toy step map P(x) = x - atan(x) (componentwise), fixed point 0.  Undamped Newton
    on F = -atan(x) diverges from |x| > 1.39; the line search must halve the steps."""

    class R:
        def __init__(self, x, J=None):
            self.state, self.jacobian = x - np.arctan(x), J
            self.success, self.status, self.reason = True, "ok", "ok"
            self.period = self.min_clearance = self.min_normal_force = 1.0

    def step(self, x, *, ground_tol=None):
        return self.R(np.asarray(x, float))

    def step_jacobian(self, x, *, ground_tol=None):
        x = np.asarray(x, float)
        return self.R(x, np.diag(1 - 1 / (1 + x ** 2)))


def test_newton_line_search_rescues_an_overshooting_start():
    x0 = np.full(8, 3.0)
    fp = find_fixed_point(_Atan(), x0, max_iter=40)
    assert fp.success, fp.reason
    assert np.max(np.abs(fp.state)) <= 1e-12


class _CountingWalker(Walker):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.n_jac = 0

    def step_jacobian(self, x, **kw):
        self.n_jac += 1
        return super().step_jacobian(x, **kw)


@pytest.mark.parametrize("which", ["nearby", "zero", "nonfinite"])
def test_jacobian_guess_starts_the_chord_steps(preset, gait, which):
    """A nearby gait's Jacobian (here: the paper's gait's, for W + 0.01) replaces the one
    at the guess: the same fixed point to the tolerance, one step Jacobian fewer, and the
    Jacobian returned is still the one at the final iterate.  A useless guess (zero: the
    plain fixed-point iteration, which does not cut the residual tenfold) is refreshed;
    a non-finite one is ignored."""
    params = preset.params.replace(W=preset.params.W + 0.01)
    J0 = {"nearby": gait.jacobian, "zero": np.zeros((8, 8)),
          "nonfinite": np.full((8, 8), np.nan)}[which]
    plain_w, guess_w = _CountingWalker(params), _CountingWalker(params)
    plain = find_fixed_point(plain_w, gait.state)
    got = find_fixed_point(guess_w, gait.state, jacobian_guess=J0)
    assert plain.success and got.success, (plain.reason, got.reason)
    assert np.max(np.abs(got.state - plain.state)) <= 1e-11
    if which == "nearby":
        assert guess_w.n_jac == plain_w.n_jac - 1
    elif which == "zero":
        assert guess_w.n_jac >= plain_w.n_jac
    else:
        assert guess_w.n_jac == plain_w.n_jac and got.state.tolist() == plain.state.tolist()
    r = guess_w.step_jacobian(got.state, ground_tol=np.inf)
    np.testing.assert_allclose(got.jacobian, r.jacobian, rtol=0, atol=1e-13)
