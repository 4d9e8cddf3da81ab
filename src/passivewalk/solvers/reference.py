"""Reference step map: scipy ``solve_ivp`` (DOP853) on the generated equations as plain
Python/numpy, with scipy's event location.  No numba anywhere.

This is the obvious implementation, kept as an independent cross-check of the
compiled path (its integrator, event location and impact are separate code)
and as the baseline of ``passivewalk bench``.  Same conventions as
:mod:`passivewalk.solvers.stepmap`.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from passivewalk.model import _generated as G
from passivewalk.model.parameters import Parameters


class ReferenceWalker:
    """Plain scipy/numpy step map of the same model (slow; for checks and benchmarks)."""

    def __init__(self, params: Parameters, rtol: float = 1e-12, atol: float = 1e-12,
                 t_max: float = 5.0):
        self.params = params
        self.p = params.as_array()
        self.rtol, self.atol, self.t_max = rtol, atol, t_max
        self.nfev = 0

    def rhs(self, t, x):
        M = np.empty((4, 4))
        F = np.empty(4)
        G.eom(x[:4], x[4:], self.p, M, F)
        return np.concatenate([x[4:], np.linalg.solve(M, F)])

    def foot_height(self, t, x):
        out = np.empty(1)
        G.swing_height(x[:4], self.p, out)
        return out[0]

    def impact(self, x):
        """Pre-impact state -> post-impact, relabelled, mirrored state (numpy solve)."""
        q, u = x[:4], x[4:]
        qn = np.array([-q[0], -q[1], q[2] + q[3] - np.pi, 2 * np.pi - q[3]])
        Kpre = np.empty((4, 4))
        Kpost = np.empty((4, 4))
        G.impact_pre(q, self.p, Kpre)
        G.impact_post(qn, self.p, Kpost)
        b = (Kpre @ u) * np.array([-1.0, 1.0, -1.0, 1.0])
        return np.concatenate([qn, np.linalg.solve(Kpost, b)])

    def step(self, x0, dense: bool = False):
        """One step map; returns dict(state, period, status, nfev[, sol])."""
        event = self.foot_height
        event.__func__.terminal = True
        event.__func__.direction = -1
        sol = solve_ivp(self.rhs, (0.0, self.t_max), np.asarray(x0, float), method="DOP853",
                        rtol=self.rtol, atol=self.atol, events=event, dense_output=dense)
        out = {"nfev": sol.nfev, "sol": sol.sol if dense else None}
        if sol.status != 1 or len(sol.t_events[0]) == 0:
            out.update(state=np.full(8, np.nan), period=np.nan, status="no_heelstrike")
            return out
        x_ev = sol.y_events[0][0]
        out.update(state=self.impact(x_ev), period=float(sol.t_events[0][0]), status="ok",
                   pre_impact=x_ev)
        return out
