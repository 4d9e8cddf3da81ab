"""The step map's integration and failure-detection options (a plain dataclass).

Its own module, with no compiled code: the study layer reads its defaults
(``study.config.SolverSettings``) without importing numba or the kernels.
``passivewalk.solvers.stepmap`` re-exports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Options"]


@dataclass(frozen=True)
class Options:
    """Integration and failure-detection options of the step map.

    rtol, atol : DOP853 tolerances (every state component, and the variational
        matrix when the Jacobian is integrated).
    t_max : no heelstrike within this time -> ``no_heelstrike``.
    max_steps : integrator step limit -> ``max_steps``.
    hip_min : stance hip below this height -> ``fell``.
    ground_tol : initial swing-foot height below -ground_tol -> ``invalid_state``.
    allow_scuff : let the swing foot pass through the ground mid-swing (while
        theta_sw >= pi) instead of failing with ``scuff``; the gait is then found
        with min_clearance < 0 and reported as not stable.  For parameter studies.
    """

    rtol: float = 1e-12
    atol: float = 1e-12
    t_max: float = 5.0
    max_steps: int = 20000
    hip_min: float = 0.5
    ground_tol: float = 1e-6
    allow_scuff: bool = False

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "t_max", "hip_min"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"option {name}: must be a positive finite number, got {v!r}")
        if not (isinstance(self.max_steps, int) and self.max_steps > 0):
            raise ValueError(f"option max_steps: must be a positive integer, got {self.max_steps!r}")
        if not (self.ground_tol >= 0):
            raise ValueError(f"option ground_tol: must be >= 0, got {self.ground_tol!r}")
