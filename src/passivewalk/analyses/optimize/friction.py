"""The friction constraint of a gait optimisation: the friction coefficient a gait needs.

:func:`friction_required` is a module-level function (picklable, as
``Problem.friction_metric`` must be for worker processes): the largest ratio
|tangential| / normal ground force on the stance foot over the stance phase,
located by :meth:`passivewalk.solvers.stepmap.Walker.gait_metrics` (one extra
recorded step from q*, default step-map options).
"""

from __future__ import annotations

import math

from passivewalk.model.parameters import Parameters
from passivewalk.solvers.stepmap import Options, Walker

__all__ = ["friction_required"]


def friction_required(params: Parameters, fixed_point) -> float | None:
    """Least Coulomb friction coefficient for which the stance foot of the gait
    ``fixed_point`` (a FixedPointResult at ``params``) does not slip; None when the
    gait's contact loads could not be located (the constraint is then not
    evaluated: the record's ``friction_required`` stays NaN)."""
    m = getattr(fixed_point, "metrics", None)
    if m is None:
        m = Walker(params, Options()).gait_metrics(fixed_point.state)
    if m.status != "ok" or not math.isfinite(m.friction_required):
        return None
    return float(m.friction_required)
