"""Static instability (``model.statics.static_margin``) against the model's own potential.

Independent route: the generated kinematics (``_generated.energy``, ``points``) of
the walker on level ground (alpha = 0) standing with parallel legs (theta_sw = pi)
rocked by a pitch theta on its feet.  The potential V(theta) of the two legs at rest
has, at its equilibrium near upright, negative curvature (unstable: it cannot stand)
exactly when ``static_margin`` > 0.  Cases with R2 > 0 and R1 < Zcm < R1 + R2 are the
ones where Zcm - R1 would give the wrong answer.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from passivewalk.model import _generated as G
from passivewalk.model.parameters import get_preset
from passivewalk.model.statics import static_margin

PAPER = get_preset("coleman2001").params


def _potential(theta: float, p: np.ndarray) -> float:
    e = np.empty(2)
    G.energy(np.array([0.0, 0.0, theta, np.pi]), np.zeros(4), p, e)
    return float(e[1])


def _curvature_at_equilibrium(p: np.ndarray, h: float = 1e-4) -> tuple[float, float]:
    """(theta*, V''(theta*)) at the zero of V' in [-0.6, 0.6] (central differences)."""
    dV = lambda t: (_potential(t + h, p) - _potential(t - h, p)) / (2 * h)    # noqa: E731
    t0 = brentq(dV, -0.6, 0.6, xtol=1e-13)
    d2 = (_potential(t0 + h, p) - 2 * _potential(t0, p) + _potential(t0 - h, p)) / h ** 2
    return t0, d2


@pytest.mark.parametrize("R1, R2, Zcm, Xcm", [
    (0.10, 0.10, 0.15, 0.0),      # R1 < Zcm < R1 + R2: can stand (Zcm - R1 would say not)
    (0.10, 0.10, 0.19, 0.0),
    (0.10, 0.10, 0.21, 0.0),      # just above R1 + R2: cannot
    (0.05, 0.20, 0.22, 0.004),    # tilted equilibrium (Xcm != 0), can stand
    (0.05, 0.20, 0.28, -0.004),   # tilted, cannot
    (0.00, 0.15, 0.12, 0.0),      # sphere foot
    (0.1236, 0.0, 0.3137, 0.0),   # the paper's toy: cannot stand
])
def test_sign_of_the_potential_curvature(R1, R2, Zcm, Xcm):
    params = PAPER.replace(alpha=0.0, R1=R1, R2=R2, Zcm=Zcm, Xcm=Xcm)
    p = params.as_array()
    t0, curv = _curvature_at_equilibrium(p)
    m = static_margin(params)
    assert m == pytest.approx(Zcm - (R1 + R2), abs=1e-15)
    assert (curv < 0) == (m > 0)
    # both legs, mass 1 each: V'' = -2 sign(m) sqrt(Xcm^2 + m^2) (the module's derivation)
    assert curv == pytest.approx(-2 * np.sign(m) * np.hypot(Xcm, m), rel=1e-5)
    # the posture is the one meant: both feet on the ground, C at height R1 + R2
    out = np.empty((3, 7))
    G.points(np.array([0.0, 0.0, t0, np.pi]), p, out)
    assert abs(out[2, 6]) < 1e-12 and out[2, 0] == pytest.approx(R1 + R2, abs=1e-12)


def test_mapping_and_parameters_agree():
    params = PAPER.replace(R2=0.05)
    assert static_margin(params) == static_margin(params.as_dict())
    assert static_margin({"Zcm": 0.3, "R1": 0.1, "R2": 0.05}) == pytest.approx(0.15)
    assert static_margin(PAPER) == pytest.approx(0.3137 - 0.1236)
