"""Continuation must not jump across a fold onto another branch.

A toy model with the step-map interface has fixed points x0^3 - x0 = c(alpha)
(an S-shaped branch: two folds at c = +-2/(3 sqrt 3)); following the lower branch
while c rises past its fold must end in 'not_reached', never reach the target
on the upper branch.
"""

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import brentq

from passivewalk import get_preset
from passivewalk.solvers.continuation import continue_gait


@dataclass
class _Res:
    state: np.ndarray
    jacobian: np.ndarray | None = None
    status: str = "ok"
    reason: str = "ok"
    period: float = 1.0
    min_clearance: float = 1.0
    min_normal_force: float = 1.0

    @property
    def success(self):
        return True


def toy(c0, c1):
    class Toy:
        def __init__(self, params):
            self.c = c0 + (c1 - c0) * (params.alpha - 0.01) / 0.08

        def _P(self, x):
            y = 0.5 * x.copy()
            y[0] = x[0] - 0.2 * (x[0] ** 3 - x[0] - self.c)
            return y

        def step(self, x, *, ground_tol=None):
            return _Res(self._P(np.asarray(x, float)))

        def step_jacobian(self, x, *, ground_tol=None):
            x = np.asarray(x, float)
            J = 0.5 * np.eye(8)
            J[0, 0] = 1 - 0.2 * (3 * x[0] ** 2 - 1)
            return _Res(self._P(x), J)
    return Toy


@pytest.mark.parametrize("c0, c1", [(-10, 1), (-1, 1), (-3, 3)])
def test_no_jump_across_a_fold(c0, c1):
    P0 = get_preset("coleman2001").params
    x0 = np.zeros(8)
    x0[0] = brentq(lambda x: x ** 3 - x - c0, -10, -0.58)
    res = continue_gait(toy(c0, c1), P0.replace(alpha=0.01), x0, P0.replace(alpha=0.09))
    assert res.status == "not_reached", res.reason
    c_reached = c0 + (c1 - c0) * res.s_reached
    assert c_reached <= 2 / (3 * np.sqrt(3)) + 1e-9     # stopped before the fold
    assert all(x[0] < -0.57 for _, x, _ in res.path)     # never left the lower branch


def test_reaches_target_on_a_monotone_branch():
    P0 = get_preset("coleman2001").params
    x0 = np.zeros(8)
    x0[0] = brentq(lambda x: x ** 3 - x + 10, -10, -0.58)
    res = continue_gait(toy(-10, -1), P0.replace(alpha=0.01), x0, P0.replace(alpha=0.09))
    assert res.status == "ok" and res.s_reached == 1.0
    assert res.fixed_point.state[0] ** 3 - res.fixed_point.state[0] == pytest.approx(-1, abs=1e-9)
