"""passivewalk: stability of passive-dynamic walkers.

The 3D walker of Coleman, Garcia, Mombaur & Ruina, "Prediction of stable
walking for a toy that cannot stand", Phys. Rev. E 64, 022901 (2001): two rigid
legs on a frictionless hinge, toroidal feet (the paper's gait: discs; also sphere
and point feet) rolling without slip on a slope,
plastic no-slip heelstrikes.  Conventions: see the README (and MODEL.md).

Main entry points::

    from passivewalk import get_preset, Walker, find_fixed_point, solve_gait
    sol = solve_gait("coleman2001", {"alpha": 0.074})
    sol.fixed_point.max_abs_eigenvalue
"""

__version__ = "0.1.0"

from passivewalk import _cache, _numba_speedups

NUMBA_CACHE = _cache.configure()     # before any compiled kernel is defined
_numba_speedups.apply()              # faster typing, same code (before any compile)


from passivewalk.solvers.continuation import ContinuationResult, continue_gait
from passivewalk.solvers.fixedpoint import FixedPointResult, fd_jacobian, find_fixed_point
from passivewalk.analyses.gait import GaitSolution, gait_to_dict, solve_gait
from passivewalk.model.parameters import (PARAM_NAMES, PRESETS, ParameterError, Parameters, ParameterWarning,
                         Preset, get_preset)
from passivewalk.solvers.stepmap import STATUS_NAMES, Options, StepResult, Walker
from passivewalk.solvers.metrics import GaitMetrics, gait_metrics

__all__ = [
    "__version__", "PARAM_NAMES", "PRESETS", "Parameters", "ParameterError", "ParameterWarning",
    "Preset", "get_preset", "Options", "Walker", "StepResult", "STATUS_NAMES",
    "FixedPointResult", "find_fixed_point", "fd_jacobian", "ContinuationResult",
    "continue_gait", "GaitSolution", "solve_gait", "gait_to_dict", "GaitMetrics",
    "gait_metrics",
]
