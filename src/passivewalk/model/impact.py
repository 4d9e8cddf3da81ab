"""Heelstrike, leg swap and mirror (compiled).

Heelstrike (docs/model.md): the configuration is continuous; the post-impact
speeds, with the old swing foot B now rolling without slip, satisfy four
linear momentum balances -- the whole system's angular momentum about the new
contact point (3) and the old stance leg's angular momentum about the hinge
axis through its hip (1) are conserved.

Leg swap + mirror y -> -y makes the new stance leg a left leg again:
phi' = -phi, psi' = -psi, theta_st' = theta_st + theta_sw - pi,
theta_sw' = 2 pi - theta_sw.  Under the mirror, angular momentum (a
pseudovector) maps L -> -M L with M = diag(1, -1, 1), and the swing leg's
momentum about the hinge, a' . L_B' = a . L_A, is unchanged; so the
post-impact speeds u' in the mirrored labelling solve

    Kpost(q') u' = S Kpre(q) u,   S = diag(-1, 1, -1, 1).

Float64 states; ``impact_jacobian`` is exact (to rounding) from the generated
derivatives of the momentum matrices (no complex-step code is compiled).
"""

from __future__ import annotations

import numpy as np

from passivewalk.model.dynamics import (N_STATE, impact_post_derivatives, impact_pre_derivatives,
                                       jit, jit_inline, lu_factor, lu_solve, velocities)

PI = np.pi


@jit
def mirror_configuration(q, out):
    """Leg swap + mirror of the configuration (4,) into ``out``."""
    out[0] = -q[0]
    out[1] = -q[1]
    out[2] = q[2] + q[3] - PI
    out[3] = 2.0 * PI - q[3]


@jit_inline
def impact_map(x, p, out):
    """Pre-impact state x (8,) -> post-impact, relabelled and mirrored state (8,) (float64)."""
    q = x[0:4]
    u = x[4:8]
    qn = np.empty(4, dtype=x.dtype)
    mirror_configuration(q, qn)
    Kpre = np.empty((4, 4), dtype=x.dtype)
    Kpost = np.empty((4, 4), dtype=x.dtype)
    # The kernels with derivatives (``impact_jacobian`` needs them anyway) give the same K
    # bit for bit; using them here saves compiling the plain ones (dK is not needed).
    dK = np.empty((4, 4, 4), dtype=x.dtype)
    impact_pre_derivatives(q, p, Kpre, dK)
    impact_post_derivatives(qn, p, Kpost, dK)
    b = np.empty(4, dtype=x.dtype)
    for i in range(4):
        s = 0.0 * x[0]
        for j in range(4):
            s += Kpre[i, j] * u[j]
        b[i] = s
    b[0] = -b[0]
    b[2] = -b[2]
    piv = np.empty(4, dtype=np.int64)
    lu_factor(Kpost, piv)          # the LU kernels of state_jacobian (no extra compile)
    lu_solve(Kpost, piv, b)
    for i in range(4):
        out[i] = qn[i]
        out[4 + i] = b[i]


@jit_inline
def impact_jacobian(x, p, J):
    """Jacobian (8, 8) of ``impact_map`` at x (float64), from the generated derivatives.

    q' = m(q) is linear (its Jacobian Jm below) and u' = Kpost(q')^-1 S Kpre(q) u, so
    du'/du = Kpost^-1 S Kpre and
    du'/dq_k = Kpost^-1 (S dKpre/dq_k u - sum_j dKpost/dq'_j Jm[j, k] u').
    """
    q = x[0:4]
    u = x[4:8]
    qn = np.empty(4)
    mirror_configuration(q, qn)
    Kpre = np.empty((4, 4))
    dKpre = np.empty((4, 4, 4))
    Kpost = np.empty((4, 4))
    dKpost = np.empty((4, 4, 4))
    impact_pre_derivatives(q, p, Kpre, dKpre)
    impact_post_derivatives(qn, p, Kpost, dKpost)
    Jm = np.zeros((4, 4))
    Jm[0, 0] = -1.0
    Jm[1, 1] = -1.0
    Jm[2, 2] = 1.0
    Jm[2, 3] = 1.0
    Jm[3, 3] = -1.0
    S = np.array([-1.0, 1.0, -1.0, 1.0])
    piv = np.empty(4, dtype=np.int64)
    lu_factor(Kpost, piv)
    un = np.empty(4)
    for i in range(4):
        s = 0.0
        for j in range(4):
            s += Kpre[i, j] * u[j]
        un[i] = S[i] * s
    lu_solve(Kpost, piv, un)
    for i in range(N_STATE):
        for j in range(N_STATE):
            J[i, j] = 0.0
    for i in range(4):
        for j in range(4):
            J[i, j] = Jm[i, j]
    col = np.empty(4)
    for k in range(4):
        for i in range(4):
            col[i] = S[i] * Kpre[i, k]
        lu_solve(Kpost, piv, col)
        for i in range(4):
            J[4 + i, 4 + k] = col[i]
        for i in range(4):
            s = 0.0
            for j in range(4):
                s += S[i] * dKpre[k, i, j] * u[j]
                for m in range(4):
                    s -= Jm[m, k] * dKpost[m, i, j] * un[j]
            col[i] = s
        lu_solve(Kpost, piv, col)
        for i in range(4):
            J[4 + i, k] = col[i]


@jit_inline
def normal_impulse(x_pre, x_post, p):
    """Normal component of the ground's impulse on the new stance foot.

    The only external impulse is at the new contact, so it equals the change of
    total linear momentum (z is unchanged by the mirror).  A plastic impact on
    a non-sticky floor needs it >= 0.
    """
    vel = np.empty((3, 5))
    velocities(x_pre[0:4], x_pre[4:8], p, vel)
    pz_pre = vel[2, 1] + vel[2, 2]
    velocities(x_post[0:4], x_post[4:8], p, vel)
    pz_post = vel[2, 1] + vel[2, 2]
    return pz_post - pz_pre


def mirror_state(x: np.ndarray) -> np.ndarray:
    """Leg swap + mirror of a full state (8,), without an impact (pure relabelling).

    Rates transform as the derivative of the configuration map.  It is an
    involution: mirror_state(mirror_state(x)) == x.
    """
    x = np.asarray(x, dtype=np.float64)
    q, u = x[:4], x[4:]
    out = np.empty(8)
    out[:4] = [-q[0], -q[1], q[2] + q[3] - np.pi, 2 * np.pi - q[3]]
    out[4:] = [-u[0], -u[1], u[2] + u[3], -u[3]]
    return out
