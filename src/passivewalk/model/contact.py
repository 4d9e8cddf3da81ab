"""Ground reaction on the stance foot and heelstrike impulse, and their friction ratios.

Contact force (docs/model.md, "Contact loads and friction").  The only external forces are
gravity and the ground's force F at the stance contact (no contact torque), so
Newton's law for the whole walker (two legs of mass 1) gives

    F = sum_legs m (a_G - g),

with a_G the *absolute* accelerations of the legs' centres of mass.  The
generated ``contact_force`` evaluates a_G = Jv(q) du/dt + (dJv/dt) u from the
velocity Jacobians Jv of the absolute centre-of-mass velocities v_G =
w_A x (G - P_A) (contact material point at rest) and their rates; du/dt comes
from the equations of motion.  (Second differences of the positions relative to
the contact point would be wrong: for R1 > 0 or R2 > 0 the contact point moves
along the ground.)  Axes are the slope frame: x downhill, y left, z normal.

Heelstrike impulse: the only impulsive external force is at the new contact
(the old stance foot leaves with none), so the ground's impulse equals the
change of total linear momentum, p_post - p_pre.  The post-impact state is in
the relabelled, mirrored frame (y -> -y), so its momentum is mirrored back.

friction ratio = |tangential component| / normal component: the smallest
Coulomb friction coefficient for which the foot does not slip (meaningful while
the normal component is positive).
"""

from __future__ import annotations

import numpy as np

from passivewalk.model.dynamics import N_STATE, contact_force, jit, jit_inline, rhs_work, velocities

__all__ = ["ground_force", "friction_ratio", "heelstrike_impulse", "contact_ratio"]


@jit_inline
def ground_force(x, p, out):
    """Force of the ground on the stance foot at stance state x (8,) into out (3,)
    (slope axes; out[2] the normal component), with du/dt from the equations of motion."""
    xd = np.empty(N_STATE)
    rhs_work(x, p, xd, np.empty((4, 4)), np.empty(4))    # the integrator's right-hand side
    contact_force(x[0:4], x[4:8], xd[4:8], p, out)


@jit
def friction_ratio(F):
    """|tangential| / normal of a force or impulse F (3,) in slope axes."""
    return np.sqrt(F[0] * F[0] + F[1] * F[1]) / F[2]


@jit
def contact_ratio(x, p):
    """(normal force, friction ratio) of the ground force at stance state x."""
    F = np.empty(3)
    ground_force(x, p, F)
    return F[2], friction_ratio(F)


@jit
def heelstrike_impulse(x_pre, x_post, p, out):
    """Ground impulse on the new stance foot (3,), pre-impact slope axes.

    x_pre : state just before the heelstrike; x_post : the state after it,
    relabelled and mirrored (``impact_map``'s output).  Impulse = change of
    total linear momentum (leg masses 1); the mirror maps y -> -y.
    """
    vel = np.empty((3, 5))
    velocities(x_pre[0:4], x_pre[4:8], p, vel)
    px, py, pz = vel[0, 1] + vel[0, 2], vel[1, 1] + vel[1, 2], vel[2, 1] + vel[2, 2]
    velocities(x_post[0:4], x_post[4:8], p, vel)
    out[0] = vel[0, 1] + vel[0, 2] - px
    out[1] = -(vel[1, 1] + vel[1, 2]) - py
    out[2] = vel[2, 1] + vel[2, 2] - pz
