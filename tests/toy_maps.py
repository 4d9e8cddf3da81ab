"""Synthetic maps with known bifurcations, offering the step-map interface
(``step``, ``step_jacobian`` returning :class:`~passivewalk.solvers.branch.MapResult`):

* ``FoldMap``: x' = x + mu - x^2 + 0.3 y, y' = 0.  Its Jacobian has an exact zero
  eigenvalue (like the walker's); fixed points x = +-sqrt(mu): a fold at mu = 0,
  period doubling at x = 1 (mu = 1); the period-2 orbit is x = 1 +- sqrt(mu - 1),
  with multiplier 5 - 4 mu: it doubles again at mu = 1.5.
* ``DelayedLogistic``: (x, y) -> (mu x (1 - y), x); fixed point 1 - 1/mu,
  Neimark-Sacker at mu = 2 with eigenvalues exp(+-i pi/3).
* ``Henon``: (x, y) -> (1 - a x^2 + y, b x): fold at a = -(1-b)^2/4, period
  doubling at a = 3 (1-b)^2/4.
"""

from __future__ import annotations

import math

import numpy as np

from passivewalk.solvers.branch import MapResult


class FoldMap:
    def __init__(self, mu, fail_above=math.inf, fail_status="fell"):
        self.mu, self.fail_above, self.fail_status = mu, fail_above, fail_status

    def step(self, x, *, ground_tol=None):
        x = np.asarray(x, float)
        if self.mu > self.fail_above:
            return MapResult(x, status=self.fail_status, reason=f"mu={self.mu} beyond the edge")
        return MapResult(np.array([x[0] + self.mu - x[0] ** 2 + 0.3 * x[1], 0.0]),
                         min_clearance=0.3 - x[0], min_normal_force=0.4 - self.mu)

    def step_jacobian(self, x, *, ground_tol=None):
        r = self.step(x)
        if not r.success:
            return r
        return MapResult(r.state, min_clearance=r.min_clearance,
                         min_normal_force=r.min_normal_force,
                         jacobian=np.array([[1 - 2 * x[0], 0.3], [0.0, 0.0]]))


class DelayedLogistic:
    def __init__(self, mu):
        self.mu = mu

    def step(self, x, *, ground_tol=None):
        return MapResult(np.array([self.mu * x[0] * (1 - x[1]), x[0]]))

    def step_jacobian(self, x, *, ground_tol=None):
        return MapResult(self.step(x).state,
                         jacobian=np.array([[self.mu * (1 - x[1]), -self.mu * x[0]], [1.0, 0.0]]))


B = 0.3


class Henon:
    def __init__(self, a):
        self.a = a

    def step(self, x, *, ground_tol=None):
        return MapResult(np.array([1 - self.a * x[0] ** 2 + x[1], B * x[0]]))

    def step_jacobian(self, x, *, ground_tol=None):
        return MapResult(self.step(x).state,
                         jacobian=np.array([[-2 * self.a * x[0], 1.0], [B, 0.0]]))
