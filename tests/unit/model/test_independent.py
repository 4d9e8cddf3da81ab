"""Independent checks of the physical numbers the step map reports.

Nothing here reuses the code path it checks:

- the kinematics (rotations, body points, velocities) are written again below
  in plain numpy from docs/model.md, with angular velocities from complex-step
  derivatives of the rotation matrices and no rolling-constraint algebra from
  the derivation;
- the ground force is Newton's law for the whole walker, F = sum m (a_G - g),
  with the *absolute* accelerations of the two centres of mass taken by
  finite differences (of the independent velocities along the flow, and in
  time along a trajectory re-integrated by scipy);
- the clearance is the lowest interior local minimum of h_sw (independent
  h_sw) along a trajectory re-integrated by scipy's DOP853 at tight tolerance,
  located by a bounded scalar minimiser on its dense output.

To check a new located quantity (e.g. a friction ratio), add a function of
(x, xdot) to ``DENSE_QUANTITIES`` and a row to ``LOCATED``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from passivewalk.model import dynamics as D

# ---------------------------------------------------------------- independent kinematics


def _Rx(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.array([[o, z, z], [z, c, -s], [z, s, c]])


def _Ry(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.array([[c, z, s], [z, o, z], [-s, z, c]])


def _Rz(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.array([[c, -s, z], [s, c, z], [z, z, o]])


def _par(p):
    names = ("alpha", "W", "R1", "R2", "Xcm", "Ycm", "Zcm")
    return dict(zip(names, p[:7]))


def kinematics(q, p):
    """Rotations and body points of docs/model.md, relative to the stance contact point.

    Returns (R_A, R_B, C, G_A, G_B, P_B): C is the vector from the contact point
    to the centre of the stance foot's circle (R2 n + R1 u), P_B the lowest point
    of the swing foot.  Works for complex q (complex-step derivatives).
    """
    k = _par(p)
    phi, psi, th_st, th_sw = q
    E = _Rz(phi) @ _Rx(psi)
    RA = E @ _Ry(th_st)
    RB = RA @ _Ry(th_sw - np.pi)
    n = np.array([0.0, 0.0, 1.0])
    a = RA[:, 1]
    w = n - (a @ n) * a
    u = w / np.sqrt(w @ w)
    C = k["R2"] * n + k["R1"] * u
    OA = C - RA @ np.array([0.0, 0.0, k["R1"] + k["R2"]])
    HA = OA + RA @ n
    GA = OA + RA @ np.array([k["Xcm"], k["Ycm"], k["Zcm"]])
    HB = HA - k["W"] * a
    OB = HB - RB @ n
    GB = OB + RB @ np.array([k["Xcm"], -k["Ycm"], k["Zcm"]])
    CB = OB + RB @ np.array([0.0, 0.0, k["R1"] + k["R2"]])
    # lowest point of B's foot: its circle's lowest point, then down by R2
    PB = CB - k["R1"] * u - k["R2"] * n
    return RA, RB, C, GA, GB, PB


def swing_height(x, p) -> float:
    """h_sw from the independent kinematics."""
    return float(np.real(kinematics(x[:4], p)[5][2]))


def _ang_vel(R, Rdot):
    S = Rdot @ R.T
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def cm_velocities(x, p):
    """Absolute velocities (world axes) of the two legs' centres of mass at state x.

    The contact material point is at rest (rolling, docs/model.md), so the stance
    foot's circle centre moves with v_C = w_A x C, and every point rigidly
    attached moves with v_C + w x (r - C).  Angular velocities from complex-step
    time derivatives of the rotation matrices (q' = the rates in x).
    """
    q, u = np.asarray(x[:4], dtype=float), np.asarray(x[4:], dtype=float)
    h = 1e-30
    RA, RB, C, GA, GB, _ = kinematics(q, p)
    RAc, RBc, *_ = kinematics(q + 1j * h * u, p)
    wA = _ang_vel(RA, RAc.imag / h)
    wB = _ang_vel(RB, RBc.imag / h)
    vC = np.cross(wA, C)
    vGA = vC + np.cross(wA, GA - C)
    # B hangs from A at the hip: v_HB from A's rigid motion, then B's rotation
    k = _par(p)
    HB = C - RA @ np.array([0.0, 0.0, k["R1"] + k["R2"]]) + RA @ np.array([0, 0, 1.0]) \
        - k["W"] * RA[:, 1]
    vHB = vC + np.cross(wA, HB - C)
    vGB = vHB + np.cross(wB, GB - HB)
    return np.real(vGA), np.real(vGB)


def gravity(p):
    return np.array([np.sin(p[0]), 0.0, -np.cos(p[0])])


def newton_force_flow(x, p, eps=1e-4):
    """F = sum m (a_G - g), a_G = d/dt v_G along the flow by 4th-order central differences
    of the independent velocities in the state direction f = dx/dt (the code's dynamics)."""
    f = D.rhs_py(x, p)
    vs = [cm_velocities(x + s * eps * f, p) for s in (-2, -1, 1, 2)]
    acc = [(v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * eps) for v in zip(*vs)]
    return acc[0] + acc[1] - 2 * gravity(p)


def code_contact_force(x, p):
    out = np.empty(3)
    f = D.rhs_py(x, p)
    D.contact_force(x[:4], x[4:], f[4:], p, out)
    return out


# ---------------------------------------------------------------- dense re-integration


def reintegrate(x0, p, t_end, rtol=1e-13, atol=1e-13):
    """scipy DOP853 with dense output from x0 over [0, t_end] (no events)."""
    sol = solve_ivp(lambda t, x: D.rhs_py(x, p), (0.0, t_end), np.asarray(x0, float),
                    method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    assert sol.success, sol.message
    return sol


def dense_interior_minima(fun, t0, t1, n=4000, xatol=1e-12):
    """Interior local minima (t, value) of the scalar function fun on (t0, t1): grid
    brackets, each refined by a bounded Brent minimiser."""
    ts = np.linspace(t0, t1, n)
    vs = np.array([fun(t) for t in ts])
    out = []
    for i in range(1, n - 1):
        if vs[i] <= vs[i - 1] and vs[i] <= vs[i + 1]:
            r = minimize_scalar(fun, bounds=(ts[i - 1], ts[i + 1]), method="bounded",
                                options={"xatol": xatol})
            out.append((float(r.x), float(r.fun)))
    return out


def dense_min(fun, t0, t1, n=2000):
    """Global minimum of fun on [t0, t1]: the endpoints and every located interior minimum."""
    cands = [(t0, fun(t0)), (t1, fun(t1))] + dense_interior_minima(fun, t0, t1, n)
    return min(cands, key=lambda c: c[1])


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def step(walker, preset):
    """One step of the paper's gait from its printed q*, with a dense scipy trajectory."""
    x0 = np.array(preset.state)
    r = walker.step(x0)
    assert r.success, r.reason
    sol = reintegrate(x0, walker._p, r.period)
    return x0, r, sol


# ---------------------------------------------------------------- tests


def test_independent_kinematics_match_generated_points(walker, step):
    """The independent kinematics are docs/model.md's: same points and velocities as the
    generated code (so a disagreement below is in the forces, not in conventions)."""
    p = walker._p
    _, _, sol = step
    for t in np.linspace(0.0, sol.t[-1], 7):
        x = sol.sol(t)
        pts = np.empty((3, 7))
        D.points(x[:4], p, pts)
        _, _, C, GA, GB, PB = kinematics(x[:4], p)
        np.testing.assert_allclose(pts[:, 1], GA, atol=1e-14)
        np.testing.assert_allclose(pts[:, 4], GB, atol=1e-14)
        np.testing.assert_allclose(pts[:, 6], PB, atol=1e-14)
        assert D.foot_height(x, p) == pytest.approx(swing_height(x, p), abs=1e-14)
        vel = np.empty((3, 5))
        D.velocities(x[:4], x[4:], p, vel)
        vGA, vGB = cm_velocities(x, p)
        np.testing.assert_allclose(vel[:, 1], vGA, atol=1e-13)
        np.testing.assert_allclose(vel[:, 2], vGB, atol=1e-13)


def test_contact_force_is_newtons_law_for_the_whole_walker(walker, step):
    """Code's contact force (all three components, and normal_force) = sum m (a_G - g),
    a_G by finite differences of independent absolute velocities, at 9 states of a step.

    Dropping any bias (velocity-product) term of either leg's acceleration changes the
    force by O(|u|^2) ~ 1e-2..1e-1 here; the differences are accurate to ~1e-12."""
    p = walker._p
    _, _, sol = step
    for t in np.linspace(0.0, sol.t[-1], 9):
        x = sol.sol(t)
        F_ref = newton_force_flow(x, p)
        F = code_contact_force(x, p)
        np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-10, err_msg=f"t={t}")
        assert D.normal_force(x, D.rhs_py(x, p), p) == pytest.approx(F_ref[2], abs=1e-10)


def test_contact_force_from_time_differences_of_the_trajectory(walker, step):
    """Same law with a_G from central differences *in time* of v_G along the scipy
    trajectory (so not even the code's du/dt at the state enters the reference)."""
    p = walker._p
    _, _, sol = step
    dt = 2e-3
    for t in np.linspace(0.1, sol.t[-1] - 0.1, 5):
        vs = [cm_velocities(sol.sol(t + s * dt), p) for s in (-2, -1, 1, 2)]
        acc = [(v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * dt) for v in zip(*vs)]
        F_ref = acc[0] + acc[1] - 2 * gravity(p)
        x = sol.sol(t)
        np.testing.assert_allclose(code_contact_force(x, p), F_ref, rtol=0, atol=5e-8,
                                   err_msg=f"t={t}")


def test_contact_relative_second_differences_are_not_the_force(walker, step):
    """docs/model.md: contact-relative positions are not absolute (the contact moves as the
    disc rolls).  Their second differences give the wrong tangential force -- this
    checks that the reference above really measures something the shortcut misses."""
    p = walker._p
    _, _, sol = step
    t, dt = 0.5 * sol.t[-1], 2e-3
    pos = [kinematics(sol.sol(t + s * dt)[:4], p) for s in (-1, 0, 1)]
    acc = sum((pos[0][i] - 2 * pos[1][i] + pos[2][i]) / dt**2 for i in (3, 4))
    F_short = acc - 2 * gravity(p)
    F = code_contact_force(sol.sol(t), p)
    assert np.max(np.abs(F_short[:2] - F[:2])) > 1e-3


def test_clearance_matches_a_dense_independent_search(walker, step):
    """min_clearance = the lowest interior local minimum of h_sw, to 1e-10, from an
    independent h_sw on a scipy DOP853 (rtol 1e-13) trajectory, minima located by Brent."""
    p = walker._p
    _, r, sol = step
    T = sol.t[-1]
    mins = dense_interior_minima(lambda t: swing_height(sol.sol(t), p), 0.0, T)
    assert mins, "no interior minimum: the paper's gait has two humps"
    ref = min(v for _, v in mins)
    assert 0 < ref < 0.01
    assert r.min_clearance == pytest.approx(ref, abs=1e-10)


def test_heelstrike_time_and_state_match_the_dense_crossing(walker, step):
    """The event: the last downward zero of the independent h_sw on the scipy trajectory."""
    from scipy.optimize import brentq
    p = walker._p
    x0, r, _ = step
    sol = reintegrate(x0, p, r.period + 0.05)
    g = lambda t: swing_height(sol.sol(t), p)
    t_ev = brentq(g, r.period - 0.02, r.period + 0.02, xtol=1e-14)
    assert r.period == pytest.approx(t_ev, abs=1e-10)


# Located extrema of scalar functions of the state along the step.  Each row: the
# GaitMetrics attribute (located on the step map's dense output), a function
# (x, xdot, p) -> value computed here (the normal force by the code, the friction
# ratio from the independent Newton's-law force), and +1 for a minimum, -1 for a
# maximum.
def _friction_ratio(x, f, p):
    F = newton_force_flow(x, p)
    return float(np.hypot(F[0], F[1]) / F[2])


DENSE_QUANTITIES = {
    "normal_force": lambda x, f, p: float(D.normal_force(x, f, p)),
    "friction_ratio": _friction_ratio,
}
LOCATED = [
    ("min_normal_force", "normal_force", 1.0),
    ("friction_required", "friction_ratio", -1.0),
]


@pytest.mark.parametrize("attr, quantity, sign", LOCATED)
def test_located_extrema_against_brute_force(walker, step, attr, quantity, sign):
    """The located extremum over the step (``Walker.gait_metrics``) against a dense
    search on the scipy trajectory."""
    p = walker._p
    x0, _, sol = step
    fun = DENSE_QUANTITIES[quantity]
    val = lambda t: sign * fun(sol.sol(t), D.rhs_py(sol.sol(t), p), p)
    t_ext, ref = dense_min(val, 0.0, sol.t[-1], n=400)
    got = sign * getattr(walker.gait_metrics(x0), attr)
    # located, not sampled at integrator steps (those are ~1e-4 off for the force);
    # the tolerance covers the finite-difference force (4.9e-9, see above)
    tol = 1e-9 if quantity == "normal_force" else 5e-8
    assert got == pytest.approx(ref, abs=tol), (attr, got, ref, t_ext)
    if quantity == "normal_force":
        # the normal force of that state from Newton's law agrees as well
        assert newton_force_flow(sol.sol(t_ext), p)[2] == pytest.approx(ref, abs=1e-8)
