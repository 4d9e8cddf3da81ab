"""Physics invariants, each computed independently of the Kane assembly.

- stance conserves mechanical energy;
- velocities are the time derivatives of positions (rolling constraint);
- Newton-Euler balances hold: total moment about the contact point (no
  contact torque) and the swing leg's moment about the frictionless hinge;
- the heelstrike conserves the four stated angular momenta;
- the leg-swap mirror maps the geometry onto itself, and the mirror image
  of the walker (y -> -y) produces mirrored motion.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from passivewalk.model import dynamics as D
from passivewalk.model.impact import impact_map, mirror_state
from passivewalk.solvers.stepmap import Options, Walker, _step_core, N_STEP_INFO

MIR = np.diag([1.0, -1.0, 1.0])


def kin(x, p):
    pts, vel, fr = np.empty((3, 7)), np.empty((3, 5)), np.empty((3, 6))
    D.points(x[:4], p, pts)
    D.velocities(x[:4], x[4:], p, vel)
    D.frames(x[:4], p, fr)
    return pts, vel, fr[:, :3], fr[:, 3:]


def inertias(p):
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz = p[7], p[8], p[9], p[10], p[11], p[12]
    IA = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    return IA, MIR @ IA @ MIR


def energy_trajectory(x0, p, t_end, tol=1e-12):
    """Integrate the stance ODE plus the stance disc centre's x position; return the
    mechanical energy along it (full potential, including the downhill drop)."""
    def f(t, y):
        out = np.empty(10)
        out[:8] = D.rhs_py(y[:8], p)
        _, vel, _, _ = kin(y[:8], p)
        out[8:10] = vel[:2, 0]
        return out
    y0 = np.concatenate([x0, [0.0, 0.0]])
    sol = solve_ivp(f, (0, t_end), y0, method="DOP853", rtol=tol, atol=tol,
                    t_eval=np.linspace(0, t_end, 41))
    E = []
    for y in sol.y.T:
        x = y[:8]
        e = np.empty(2)
        D.energy(x[:4], x[4:], p, e)
        x_pa = y[8] - p[2] * np.sin(x[0]) * np.sin(x[1])
        E.append(e[0] + e[1] - 2 * np.sin(p[0]) * x_pa)
    return np.array(E), sol


def test_stance_conserves_energy(preset, p):
    E, _ = energy_trajectory(np.array(preset.state), p, 1.0)
    scale = np.max(np.abs(E))
    assert np.max(np.abs(E - E[0])) / scale <= 1e-9
    # ... and the check can fail: a wrong slope term breaks it by orders of magnitude.
    pw = p.copy()
    pw[0] *= 1.5
    Ew, sol = energy_trajectory(np.array(preset.state), pw, 1.0)
    # same integration, but evaluate the energy with the *original* slope
    Ebad = []
    for y in sol.y.T:
        e = np.empty(2)
        D.energy(y[:4], y[4:8], p, e)
        Ebad.append(e[0] + e[1] - 2 * np.sin(p[0]) * (y[8] - p[2] * np.sin(y[0]) * np.sin(y[1])))
    Ebad = np.array(Ebad)
    assert np.max(np.abs(Ebad - Ebad[0])) / np.max(np.abs(Ebad)) > 1e-4


def test_velocities_are_derivatives_of_positions(preset, p):
    """Relative positions (w.r.t. the stance disc centre) differentiate to relative velocities."""
    x = np.array(preset.state)
    h = 1e-6
    pts_p, _, _, _ = kin(np.concatenate([x[:4] + h * x[4:], x[4:]]), p)
    pts_m, _, _, _ = kin(np.concatenate([x[:4] - h * x[4:], x[4:]]), p)
    pts, vel, _, _ = kin(x, p)
    rel = lambda P: P - P[:, [0]]  # noqa: E731
    d = (rel(pts_p) - rel(pts_m)) / (2 * h)
    vCA, vGA, vGB = vel[:, 0], vel[:, 1], vel[:, 2]
    np.testing.assert_allclose(d[:, 1], vGA - vCA, atol=1e-9)
    np.testing.assert_allclose(d[:, 4], vGB - vCA, atol=1e-9)
    # rolling: the disc centre moves as w_A x (C_A - P_A)
    np.testing.assert_allclose(vCA, np.cross(vel[:, 3], pts[:, 0]), atol=1e-14)
    # angular velocity of A from the rotation matrix: skew(w) = dR/dt R^T
    _, _, RAp, _ = kin(np.concatenate([x[:4] + h * x[4:], x[4:]]), p)
    _, _, RAm, _ = kin(np.concatenate([x[:4] - h * x[4:], x[4:]]), p)
    _, _, RA, _ = kin(x, p)
    W = (RAp - RAm) / (2 * h) @ RA.T
    np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], vel[:, 3], atol=1e-9)


def _ddt(fun, x, xdot, h=1e-5):
    """Total time derivative of fun(x) along the motion: central difference along xdot."""
    return (fun(x + h * xdot) - fun(x - h * xdot)) / (2 * h)


@pytest.mark.parametrize("k", range(3))
def test_newton_euler_balances(preset, p, k):
    """The EOM's accelerations satisfy the four balance laws that determine them."""
    rng = np.random.default_rng(k)
    x = np.array(preset.state) + rng.normal(scale=0.1, size=8)
    xdot = D.rhs_py(x, p)
    g = np.array([np.sin(p[0]), 0.0, -np.cos(p[0])])
    IA, IB = inertias(p)

    def parts(y):
        pts, vel, RA, RB = kin(y, p)
        hA = RA @ IA @ RA.T @ vel[:, 3]
        hB = RB @ IB @ RB.T @ vel[:, 4]
        # positions relative to the (moving) contact point are fine for the
        # velocities' derivatives: v_G are absolute velocities.
        return np.concatenate([vel[:, 1], vel[:, 2], hA, hB])

    d = _ddt(parts, x, xdot)
    aGA, aGB, dhA, dhB = d[:3], d[3:6], d[6:9], d[9:]
    pts, vel, RA, RB = kin(x, p)
    GA, HB, GB = pts[:, 1], pts[:, 3], pts[:, 4]
    # whole system about the contact point P (origin): no contact torque
    lhs = np.cross(GA, aGA) + np.cross(GB, aGB) + dhA + dhB
    rhs = np.cross(GA, g) + np.cross(GB, g)
    np.testing.assert_allclose(lhs, rhs, atol=1e-8)
    # swing leg about the hinge axis through its hip: frictionless hinge
    a = RA[:, 1]
    mB = np.cross(GB - HB, aGB) + dhB - np.cross(GB - HB, g)
    assert abs(a @ mB) < 1e-8
    # and the check is sensitive: perturbing the accelerations breaks it
    xbad = xdot.copy()
    xbad[7] += 1e-3
    dbad = _ddt(parts, x, xbad)
    lbad = np.cross(GA, dbad[:3]) + np.cross(GB, dbad[3:6]) + dbad[6:9] + dbad[9:]
    mbad = np.cross(GB - HB, dbad[3:6]) + dbad[9:] - np.cross(GB - HB, g)
    assert max(np.max(np.abs(lbad - rhs)), abs(a @ mbad)) > 1e-5


def _momenta_pre(x, p):
    """Old labelling: total L about the swing contact point, stance leg's about the hinge."""
    pts, vel, RA, RB = kin(x, p)
    IA, IB = inertias(p)
    GA, HA, GB, PB = pts[:, 1], pts[:, 2], pts[:, 4], pts[:, 6]
    hA = RA @ IA @ RA.T @ vel[:, 3]
    hB = RB @ IB @ RB.T @ vel[:, 4]
    L = np.cross(GA - PB, vel[:, 1]) + hA + np.cross(GB - PB, vel[:, 2]) + hB
    LA = RA[:, 1] @ (np.cross(GA - HA, vel[:, 1]) + hA)
    return L, LA


def _momenta_post(xn, p):
    """New labelling (mirrored world): total L about the stance contact; swing leg's
    about the hinge; mapped back to the old world (L -> -M L; the axial scalar is invariant)."""
    pts, vel, RA, RB = kin(xn, p)
    IA, IB = inertias(p)
    GA, HB, GB = pts[:, 1], pts[:, 3], pts[:, 4]
    hA = RA @ IA @ RA.T @ vel[:, 3]
    hB = RB @ IB @ RB.T @ vel[:, 4]
    L = np.cross(GA, vel[:, 1]) + hA + np.cross(GB, vel[:, 2]) + hB
    LB = RA[:, 1] @ (np.cross(GB - HB, vel[:, 2]) + hB)
    return -MIR @ L, LB


def _pre_impact_state(walker, x):
    r = walker.step(x, record=5000)
    return r.details["x"][-1], r


def test_impact_conserves_momenta(walker, preset, p):
    x_pre, r = _pre_impact_state(walker, np.array(preset.state))
    assert abs(D.foot_height(x_pre, p)) <= 1e-13   # event located on h_sw = 0
    xn = np.empty(8)
    impact_map(x_pre, p, xn)
    np.testing.assert_allclose(xn, r.state, atol=1e-15)
    L0, LA0 = _momenta_pre(x_pre, p)
    L1, LA1 = _momenta_post(xn, p)
    np.testing.assert_allclose(L1, L0, atol=1e-12)
    assert abs(LA1 - LA0) <= 1e-12
    # Energy is lost (plastic impact) and the speeds do change.
    e0, e1 = np.empty(2), np.empty(2)
    D.energy(x_pre[:4], x_pre[4:], p, e0)
    D.energy(xn[:4], xn[4:], p, e1)
    assert e1[0] < e0[0]
    assert np.max(np.abs(mirror_state(x_pre)[4:] - xn[4:])) > 1e-2


def test_impact_at_random_states_conserves_momenta(p):
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = np.array([0.1, -0.01, 0.13, 2.85, -0.1, 0.02, 0.4, 0.3]) + rng.normal(scale=0.05, size=8)
        xn = np.empty(8)
        impact_map(x, p, xn)
        L0, LA0 = _momenta_pre(x, p)
        L1, LA1 = _momenta_post(xn, p)
        np.testing.assert_allclose(L1, L0, atol=1e-12)
        assert abs(LA1 - LA0) <= 1e-12


def test_mirror_is_involution_and_maps_geometry_onto_itself(p):
    rng = np.random.default_rng(2)
    for _ in range(5):
        x = np.array([0.1, -0.01, 0.13, 2.85, -0.1, 0.02, 0.4, 0.3]) + rng.normal(scale=0.1, size=8)
        np.testing.assert_allclose(mirror_state(mirror_state(x)), x, atol=1e-15)
        xm = mirror_state(x)
        pts, _, _, _ = kin(x, p)
        ptm, _, _, _ = kin(xm, p)
        PB = pts[:, 6]
        # new stance = old swing, seen from the old swing foot's lowest point, mirrored
        swap = [5, 4, 3, 2, 1, 0]    # C_A<-C_B, G_A<-G_B, H_A<-H_B, H_B<-H_A, G_B<-G_A, C_B<-C_A
        expect = MIR @ (pts[:, swap] - PB[:, None])
        np.testing.assert_allclose(ptm[:, :6], expect, atol=1e-13)
        np.testing.assert_allclose(ptm[:, 6], MIR @ (-PB), atol=1e-13)
        # heights are mirror-invariant: the new swing foot (old stance foot, at height 0)
        # sits -PB_z above the new contact
        assert D.foot_height(xm, p) == pytest.approx(-PB[2], abs=1e-13)


def _reflect(x):
    """Pure mirror y -> -y of a state (no leg swap): heading and bank change sign."""
    return x * np.array([-1, -1, 1, 1, -1, -1, 1, 1.0])


def _mirror_walker(p):
    """Parameters of the walker's mirror image: stance leg a right leg, swing hip on its left."""
    pm = p.copy()
    for i in (1, 5, 10, 12):   # W, Ycm, Ixy, Iyz
        pm[i] = -pm[i]
    return pm


def test_mirrored_walker_walks_the_mirrored_motion(preset, p):
    x = np.array(preset.state) + np.array([0.01, 0.02, -0.01, 0.0, 0.03, -0.02, 0.01, 0.02])
    pm = _mirror_walker(p)
    np.testing.assert_allclose(D.rhs_py(_reflect(x), pm), _reflect(D.rhs_py(x, p)), atol=1e-13)
    o = Options()
    args = (o.rtol, o.atol, o.t_max, o.max_steps, o.hip_min, np.inf)
    outs = []
    for xx, pp in ((x, p), (_reflect(x), pm)):
        xo, info = np.empty(8), np.empty(N_STEP_INFO)
        rt, ry = np.empty(200), np.empty((200, 8))
        st, n = _step_core(xx, pp, *args, xo, info, rt, ry)
        assert st == 0
        outs.append((xo, info.copy(), rt[:n].copy(), ry[:n].copy()))
    (x1, i1, t1, y1), (x2, i2, t2, y2) = outs
    np.testing.assert_allclose(t2, t1, atol=1e-12)
    np.testing.assert_allclose(y2, np.array([_reflect(y) for y in y1]), atol=1e-11)
    np.testing.assert_allclose(x2, _reflect(x1), atol=1e-11)
    assert i2[0] == pytest.approx(i1[0], abs=1e-12)       # period
