"""The floor-height step map's extras: the recorded stance, ∂P/∂h and the step length.

``Walker.step(x, h=h)`` is the step map P(x; h) onto a floor h below the stance
plane (``integrator.stance``).  Here:

* that step with its 7th-order dense output: ``metrics.record_stance(walker, x, h=h)``.
* :func:`floor_derivative`: B = ∂P/∂h exactly, from the pre-impact state x⁻.
  The event is h_sw(x) + h = 0, so moving the floor down by dh delays the
  heelstrike by dt* = −dh / ḣ_sw(x⁻) (ḣ_sw < 0 there: a later event); the
  pre-impact state moves by f(x⁻) dt*, and the impact-and-mirror map carries
  that through: B = D_impact(x⁻) · f(x⁻) · (−1/ḣ_sw(x⁻)).  The impact map itself
  does not depend on h (it depends on the configuration only).
* :func:`step_length`: s, the displacement along the slope's x axis (l) from the
  stance contact point at the start of the step to the new one at heelstrike.
  The stance foot rolls, so s = x-component of [∫₀ᵀ v_C dt + (C − contact)(0)
  − (C − contact)(T) + (P_B − contact)(T)], C the stance foot's circle centre
  and P_B the swing foot's lowest point (``dynamics.points``, ``velocities``);
  the integral by 8-point Gauss–Legendre on each integrator step's dense output
  (error far below the integrator's tolerance).
"""

from __future__ import annotations

import numpy as np

from passivewalk.model.dynamics import N_STATE, foot_height_rate, jit, points, rhs, velocities
from passivewalk.model.impact import impact_jacobian
from passivewalk.solvers import integrator as I
from passivewalk.solvers.metrics import DenseStance

__all__ = ["floor_derivative", "step_length"]

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)


def floor_derivative(x_pre, p) -> np.ndarray:
    """B = ∂P/∂h (8,) per unit floor height (l) at the pre-impact state x_pre (8,):
    D_impact(x⁻) · f(x⁻) · (−1/ḣ_sw(x⁻)) (the saltation term of the event h_sw = −h)."""
    x = np.ascontiguousarray(np.asarray(x_pre, dtype=np.float64))
    p = np.ascontiguousarray(p, dtype=np.float64)
    f = np.empty(N_STATE)
    rhs(x, p, f)
    DI = np.empty((N_STATE, N_STATE))
    impact_jacobian(x, p, DI)
    return DI @ f * (-1.0 / foot_height_rate(x, p))


@jit
def _roll_x(F, y, t, p, nodes, weights):
    """∫ v_C,x dt over the recorded steps: Gauss–Legendre on each step's dense output."""
    vel = np.empty((3, 5))
    xs = np.empty(N_STATE)
    disp = 0.0
    for j in range(F.shape[0]):
        acc = 0.0
        for k in range(nodes.shape[0]):
            I.dense_eval(F[j], y[j], 0.5 * (nodes[k] + 1.0), xs, N_STATE)
            velocities(xs[:4].copy(), xs[4:].copy(), p, vel)
            acc += weights[k] * vel[0, 0]
        disp += 0.5 * (t[j + 1] - t[j]) * acc
    return disp


def step_length(ds: DenseStance) -> float:
    """s (l): x-displacement in the slope frame from the stance contact point at the
    start of the recorded stance to the new contact point (the swing foot's lowest
    point) at its end.  Needs a successful step's recording (last state = x⁻)."""
    p = ds.p
    disp = _roll_x(ds.F, ds.y, ds.t, p, _GL_NODES, _GL_WEIGHTS)
    pts0, ptsT = np.empty((3, 7)), np.empty((3, 7))
    points(np.ascontiguousarray(ds.y[0, :4]), p, pts0)
    points(np.ascontiguousarray(ds.y[-1, :4]), p, ptsT)
    return float(disp + pts0[0, 0] - ptsT[0, 0] + ptsT[0, 6])
