"""Toroidal, sphere and point feet (R2 >= 0): invariants and an independent geometry check.

- stance conserves mechanical energy (R2 > 0, sphere and point feet);
- the heelstrike conserves the four angular momenta, computed from positions and
  velocities (not from the impact matrices), and its impulse is the change of
  linear momentum applied at the new contact point;
- the torus geometry: the lowest point of each foot, found by minimising the
  height over the torus surface (no use of the derivation's contact formula),
  is the stance contact (at height 0, at the origin) and the swing foot's
  h_sw / P_B; the stance foot's material point there is at rest (rolling),
  with the leg's rotation rate from finite differences of the generated frames;
- results are continuous as R2 -> 0.
"""

import warnings

import numpy as np
import pytest
from scipy.optimize import minimize

from passivewalk import Walker, find_fixed_point
from passivewalk.model import dynamics as D
from passivewalk.model.contact import heelstrike_impulse
from passivewalk.model.impact import impact_map, normal_impulse
from passivewalk.model.parameters import ParameterWarning
from test_physics import _momenta_post, _momenta_pre, energy_trajectory, kin  # noqa: E402

FEET = {
    "torus": {"R2": 0.05},
    "fat_torus": {"R1": 0.06, "R2": 0.06},
    "sphere": {"R1": 0.0, "R2": 0.1},
    "point": {"R1": 0.0, "R2": 0.0},
    "torus_no_hip_width": {"R2": 0.05, "W": 0.0},
}


def _params(preset, changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return preset.params.replace(**changes)


def _states(n, seed):
    rng = np.random.default_rng(seed)
    base = np.array([0.1, -0.01, -0.16, 3.44, -0.13, -0.02, 0.47, -0.39])
    return base + rng.normal(scale=[0.2, 0.1, 0.2, 0.2, 0.3, 0.3, 0.3, 0.3], size=(n, 8))


@pytest.mark.parametrize("foot", ["torus", "sphere", "point"])
def test_stance_conserves_energy(preset, foot):
    p = _params(preset, FEET[foot]).as_array()
    E, _ = energy_trajectory(np.array(preset.state), p, 1.0, tol=1e-13)
    assert np.max(np.abs(E - E[0])) / np.max(np.abs(E)) <= 1e-10
    # sensitive to the foot shape: the R2 = 0 motion is not energy-conserving with
    # the torus's geometry (a wrong contact point does work)
    if p[3] > 0:
        p0 = p.copy()
        p0[3] = 0.0
        _, sol = energy_trajectory(np.array(preset.state), p0, 1.0, tol=1e-10)
        Eb = []
        for y in sol.y.T:
            e = np.empty(2)
            D.energy(y[:4], y[4:8], p, e)
            pts, _, _, _ = kin(y[:8], p)
            Eb.append(e[0] + e[1] - 2 * np.sin(p[0]) * (y[8] - pts[0, 0]))
        assert np.max(np.abs(np.array(Eb) - Eb[0])) / np.max(np.abs(Eb)) > 1e-5


@pytest.mark.parametrize("foot", list(FEET))
def test_impact_conserves_momenta(preset, foot):
    p = _params(preset, FEET[foot]).as_array()
    for x in _states(4, seed=11):
        x[3] = 2.85 + 0.05 * np.sin(x[3])        # swing leg ahead, as at a heelstrike
        xn = np.empty(8)
        impact_map(x, p, xn)
        L0, LA0 = _momenta_pre(x, p)
        L1, LA1 = _momenta_post(xn, p)
        np.testing.assert_allclose(L1, L0, rtol=0, atol=1e-12)
        assert abs(LA1 - LA0) <= 1e-12
        # the impulse J (change of linear momentum) acts at P_B: the angular momentum
        # about the old contact changes by P_B x J
        J = np.empty(3)
        heelstrike_impulse(x, xn, p, J)
        assert J[2] == pytest.approx(normal_impulse(x, xn, p), abs=1e-15)
        pts, vel, RA, RB = kin(x, p)
        IA = np.array([[p[7], p[10], p[11]], [p[10], p[8], p[12]], [p[11], p[12], p[9]]])
        M = np.diag([1.0, -1.0, 1.0])
        IB = M @ IA @ M

        def L_origin(pts, vel, RA, RB):
            return (np.cross(pts[:, 1], vel[:, 1]) + np.cross(pts[:, 4], vel[:, 2])
                    + RA @ IA @ RA.T @ vel[:, 3] + RB @ IB @ RB.T @ vel[:, 4])
        La = L_origin(pts, vel, RA, RB)
        # post-impact, old world, about the old contact: L about P_B plus P_B x p_post
        ptn, veln, RAn, RBn = kin(xn, p)
        Lb_new = -M @ L_origin(ptn, veln, RAn, RBn)     # about P_B (new origin), old axes
        p_post = M @ (veln[:, 1] + veln[:, 2])
        Lb = Lb_new + np.cross(pts[:, 6], p_post)
        np.testing.assert_allclose(Lb - La, np.cross(pts[:, 6], J), rtol=0, atol=1e-12)


# ---------------------------------------------------------------- geometry

def _rot(phi, psi, th):
    c, s = np.cos, np.sin
    Rz = np.array([[c(phi), -s(phi), 0], [s(phi), c(phi), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, c(psi), -s(psi)], [0, s(psi), c(psi)]])
    Ry = np.array([[c(th), 0, s(th)], [0, 1, 0], [-s(th), 0, c(th)]])
    return Rz @ Rx @ Ry


def _torus_lowest(O, R, R1, R2):
    """Lowest point (world) of the torus of a leg with body origin O, rotation R,
    by minimising the height over the surface: body point (0, 0, R1 + R2)
    + R1 w(t) + R2 (cos b w(t) + sin b e_y), w(t) = (sin t, 0, -cos t)."""
    def surf(v):
        t, b = v
        w = np.array([np.sin(t), 0.0, -np.cos(t)])
        return O + R @ (np.array([0, 0, R1 + R2]) + R1 * w + R2 * (np.cos(b) * w
                                                                  + np.sin(b) * np.eye(3)[1]))
    grid = [(t, b) for t in np.linspace(-1.5, 1.5, 31) for b in np.linspace(-1.5, 1.5, 31)]
    v0 = min(grid, key=lambda v: surf(v)[2])
    r = minimize(lambda v: surf(v)[2], v0, method="Nelder-Mead",
                 options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000})
    return surf(r.x)


@pytest.mark.parametrize("foot", list(FEET))
def test_torus_geometry_and_rolling_independently(preset, foot):
    prm = _params(preset, FEET[foot])
    p = prm.as_array()
    R1, R2 = prm.R1, prm.R2
    for x in _states(3, seed=4):
        pts, vel, RA, RB = kin(x, p)
        np.testing.assert_allclose(RA, _rot(x[0], x[1], x[2]), atol=1e-14)
        np.testing.assert_allclose(RB, _rot(x[0], x[1], x[2] + x[3] - np.pi), atol=1e-14)
        HA, HB = pts[:, 2], pts[:, 3]
        OA, OB = HA - RA[:, 2], HB - RB[:, 2]     # body origins (hips at body (0, 0, 1))
        # stance foot: its lowest point is the contact, at the origin on the ground
        PA = _torus_lowest(OA, RA, R1, R2)
        assert abs(PA[2]) <= 1e-12
        np.testing.assert_allclose(PA, 0.0, atol=2e-6)
        # B's hip on the hinge axis, W to the right of A's
        np.testing.assert_allclose(HB, HA - prm.W * RA[:, 1], atol=1e-14)
        # swing foot: h_sw and P_B are its torus's lowest point
        PB = _torus_lowest(OB, RB, R1, R2)
        assert D.foot_height(x, p) == pytest.approx(PB[2], abs=1e-12)
        np.testing.assert_allclose(pts[:, 6], PB, atol=2e-6)
        # rolling: A's material point at the contact is at rest.  dR_A/dt from
        # central differences of the generated frames along the motion.
        h = 1e-6
        _, _, RAp, _ = kin(np.concatenate([x[:4] + h * x[4:], x[4:]]), p)
        _, _, RAm, _ = kin(np.concatenate([x[:4] - h * x[4:], x[4:]]), p)
        dRA = (RAp - RAm) / (2 * h)
        G_body = np.array([prm.Xcm, prm.Ycm, prm.Zcm])
        b_contact = RA.T @ (np.zeros(3) - OA)            # body coordinates of the contact
        v_contact = vel[:, 1] + dRA @ (b_contact - G_body)
        np.testing.assert_allclose(v_contact, 0.0, atol=1e-8)
        # ... and the check can fail: a body point R2 off the contact moves
        if R1 + R2 > 0:
            v_off = vel[:, 1] + dRA @ (b_contact + np.array([0, 0, 0.05]) - G_body)
            assert np.max(np.abs(v_off)) > 1e-4


# ---------------------------------------------------------------- continuity

def test_results_continuous_as_R2_goes_to_zero(preset):
    fps = {}
    for r2 in (0.0, 1e-8, 2e-8):
        fp = find_fixed_point(Walker(_params(preset, {"R2": r2})), np.array(preset.state))
        assert fp.success, fp.reason
        fps[r2] = fp
    d1 = fps[1e-8].state - fps[0.0].state
    d2 = fps[2e-8].state - fps[0.0].state
    assert 1e-10 < np.max(np.abs(d1)) < 1e-6            # O(1e-8), not a jump, not zero
    np.testing.assert_allclose(d2, 2 * d1, rtol=0, atol=0.02 * np.max(np.abs(d1)))
    dl = fps[1e-8].max_abs_eigenvalue - fps[0.0].max_abs_eigenvalue
    assert abs(dl) < 1e-6
    assert abs(fps[1e-8].period - fps[0.0].period) < 1e-6


@pytest.mark.parametrize("foot", ["torus", "sphere"])
def test_exact_step_jacobian_matches_central_differences(preset, foot):
    """Variational equations + saltation + impact Jacobian with R2 > 0, against
    central differences of the step map (h = 1e-5: measured differences ~2e-9)."""
    from passivewalk.solvers.fixedpoint import fd_jacobian
    w = Walker(_params(preset, FEET[foot]))
    x = np.array(preset.state)
    r = w.step_jacobian(x, ground_tol=np.inf)
    assert r.success, r.reason
    Jfd, _ = fd_jacobian(w, x, 1e-5)
    np.testing.assert_allclose(r.jacobian, Jfd, rtol=0, atol=2e-8)


@pytest.mark.parametrize("foot", ["torus", "sphere", "point", "torus_no_hip_width"])
def test_newton_euler_balances(preset, foot):
    """The EOM's accelerations satisfy the balance laws that determine them: the whole
    walker's moment about the contact point (the ground force acts there, no contact
    torque) and the swing leg's moment about the frictionless hinge.  Accelerations and
    rates of angular momentum by central differences in time of the generated velocities."""
    p = _params(preset, FEET[foot]).as_array()
    g = np.array([np.sin(p[0]), 0.0, -np.cos(p[0])])
    IA = np.array([[p[7], p[10], p[11]], [p[10], p[8], p[12]], [p[11], p[12], p[9]]])
    M = np.diag([1.0, -1.0, 1.0])
    IB = M @ IA @ M

    def parts(y):
        pts, vel, RA, RB = kin(y, p)
        return np.concatenate([vel[:, 1], vel[:, 2], RA @ IA @ RA.T @ vel[:, 3],
                               RB @ IB @ RB.T @ vel[:, 4]])

    for x in _states(3, seed=21):
        xdot = D.rhs_py(x, p)
        h = 1e-5
        d = (parts(x + h * xdot) - parts(x - h * xdot)) / (2 * h)
        aGA, aGB, dhA, dhB = d[:3], d[3:6], d[6:9], d[9:]
        pts, vel, RA, RB = kin(x, p)
        GA, HB, GB = pts[:, 1], pts[:, 3], pts[:, 4]
        lhs = np.cross(GA, aGA - g) + np.cross(GB, aGB - g) + dhA + dhB
        np.testing.assert_allclose(lhs, 0.0, atol=1e-8)
        mB = np.cross(GB - HB, aGB - g) + dhB
        assert abs(RA[:, 1] @ mB) < 1e-8
        # sensitive: the balance about a point R2 = 0.05 above the contact fails
        off = np.array([0.0, 0.0, 0.05])
        bad = np.cross(GA - off, aGA - g) + np.cross(GB - off, aGB - g) + dhA + dhB
        assert np.max(np.abs(bad)) > 1e-4
