"""passivewalk: stability of passive-dynamic walkers.

The 3D walker of Coleman, Garcia, Mombaur & Ruina, "Prediction of stable
walking for a toy that cannot stand", Phys. Rev. E 64, 022901 (2001): two rigid
legs on a frictionless hinge, toroidal feet (the paper's gait: discs; also sphere
and point feet) rolling without slip on a slope,
plastic no-slip heelstrikes.  Conventions: docs/model.md.

Main entry points::

    from passivewalk import get_preset, Walker, find_fixed_point, solve_gait
    sol = solve_gait("coleman2001", {"alpha": 0.074})
    sol.fixed_point.max_abs_eigenvalue
"""

__version__ = "0.1.0"

from passivewalk.infra import cache as _cache

NUMBA_CACHE = _cache.configure()     # before numba is imported (by any compiled kernel)

#: The public names, each imported from its module on first access (PEP 562):
#: ``import passivewalk.study.plan`` (the workflow's Snakefile, a job that only
#: reads and writes tables) then costs no numba import and no kernel module.
_LAZY = {
    "ContinuationResult": "passivewalk.solvers.continuation",
    "continue_gait": "passivewalk.solvers.continuation",
    "FixedPointResult": "passivewalk.solvers.fixedpoint",
    "fd_jacobian": "passivewalk.solvers.fixedpoint",
    "find_fixed_point": "passivewalk.solvers.fixedpoint",
    "GaitSolution": "passivewalk.analyses.gait",
    "gait_to_dict": "passivewalk.analyses.gait",
    "solve_gait": "passivewalk.analyses.gait",
    "PARAM_NAMES": "passivewalk.model.parameters",
    "PRESETS": "passivewalk.model.parameters",
    "ParameterError": "passivewalk.model.parameters",
    "Parameters": "passivewalk.model.parameters",
    "ParameterWarning": "passivewalk.model.parameters",
    "Preset": "passivewalk.model.parameters",
    "get_preset": "passivewalk.model.parameters",
    "STATUS_NAMES": "passivewalk.solvers.stepmap",
    "Options": "passivewalk.solvers.stepmap",
    "StepResult": "passivewalk.solvers.stepmap",
    "Walker": "passivewalk.solvers.stepmap",
    "GaitMetrics": "passivewalk.solvers.metrics",
    "gait_metrics": "passivewalk.solvers.metrics",
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str):
    """A public name (imported from its module now) or a subpackage."""
    import importlib

    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value          # the next access is a plain lookup
        return value
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{name}":       # a missing dependency of a submodule
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
