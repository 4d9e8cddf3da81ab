"""Parameter studies: a seed gait, a spine and grid columns of continued gaits.

A *study* names a seed gait (a preset, optionally with some parameters
changed) and, optionally, a 2-D grid over two of the 13 parameters (each axis:
``start``, ``stop``, ``count``; values ``numpy.linspace(start, stop, count)``).
The computation fans out as independent jobs:

1. **seed** -- Newton from the preset's printed q*; with changes, continuation
   from the preset to the seed's parameters.
2. **spine** -- from the seed, continuation along the first grid parameter to
   every grid value of it (second parameter held at the seed's value), outwards
   in both directions.  One row per first-axis index ``col``.
3. **columns** -- one job per ``col``: from the spine point, continuation along
   the second parameter to every grid value of it, outwards in both directions.
   One row per grid point (``col``, ``row``).

Along a branch each gait is the start of the next continuation.  A lost
continuation (fold, fall, parameters leaving the valid set) ends the branch:
that point and every later one on it are rows with status ``not_reached``
(``invalid_parameters`` where the parameters themselves are invalid) and the
reason; the job still succeeds.  A study without a grid is its seed alone (one
row, ``col`` = ``row`` = 0).

Around a study's seed gait the workflow also runs basin probes -- slices
(:class:`BasinSpec`), radii along random rays in batches (:class:`RaySpec`),
their summary (:func:`basin_summary_rows`) and the decay of perturbations
(:class:`GaitFigures`, :func:`solve_decay`) -- and the figure jobs
(``run_*_figure``, :func:`run_stability_map`, :func:`run_animation`), which
call :mod:`passivewalk.presentation.figures` and :mod:`passivewalk.presentation.animation`; a missing
seed gait gives rows with status ``no_gait`` and figures that say why.

All quantities are non-dimensional (m = l = g = 1): see :mod:`passivewalk.dataset`
for the columns and units.  This module does no Snakemake-specific work; the
``run_*`` functions are the entry points of the workflow's thin scripts.
"""

from __future__ import annotations

import dataclasses

import contextlib
import functools
import hashlib
import json
import logging
import math
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

from passivewalk import __version__
from passivewalk.solvers.continuation import continue_gait
from passivewalk.dataset import (N_EIG, STATE_NAMES, compare_tables, config_hash,
                      git_info, read_metadata, read_table, records_to_table,
                      write_table_atomic)
from passivewalk.solvers.fixedpoint import FixedPointResult, find_fixed_point
from passivewalk.model.parameters import (PARAM_NAMES, PRESETS, ParameterError, Parameters, ParameterWarning,
                         get_preset)
from passivewalk.solvers.stepmap import Options, Walker, thread_count

__all__ = [
    "StudyConfigError", "SolverSettings", "Axis", "Seed", "Study", "Target", "load_studies",
    "reproduce_studies", "code_fingerprint", "solve_seed", "solve_spine", "solve_column",
    "follow_branch", "aggregate_records", "reproduction_rows", "warm_cache",
    "study_metadata", "job_logging", "run_warm_cache", "run_seed", "run_spine",
    "run_column", "run_aggregate", "run_reproduction", "run_stability_map",
    "SLICE_COORDS", "SliceAxis", "BasinSpec", "load_basins", "solve_basin",
    "run_basin_slice", "run_basin_figure", "RaySpec", "load_rays", "RAY_COLUMNS",
    "solve_rays", "rays_summary", "run_ray_batch", "run_ray_aggregate", "run_ray_figure",
    "basin_summary_rows", "run_basin_summary", "GaitFigures", "load_gaits", "DECAY_COLUMNS",
    "late_decay_rate", "solve_decay", "run_decay", "run_decay_figure", "run_gait_figure",
    "run_eigenvalue_figure", "run_animation",
]

log = logging.getLogger("passivewalk.study")

#: Modules whose code determines the numbers in the dataset (their source hash
#: is recorded in the metadata and drives the workflow's cache-warming rule).
CORE_MODULES = ("model/_generated", "model/dynamics", "solvers/integrator", "model/impact",
                "solvers/stepmap", "solvers/fixedpoint", "solvers/continuation",
                "model/parameters", "analyses/gait", "study", "dataset")

_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")


class StudyConfigError(ValueError):
    """A study configuration that cannot run; the message names the offending key."""


# --- configuration --------------------------------------------------------------

@dataclass(frozen=True)
class SolverSettings:
    """Tolerances of every solve in a study.

    rtol, atol, t_max, max_steps, hip_min, ground_tol : step-map options
        (:class:`passivewalk.solvers.stepmap.Options`; t_max in sqrt(l/g), hip_min and
        ground_tol in l).
    newton_tol : max |P(q) - q| accepted as a fixed point.
    max_rel_step, min_ds : continuation's largest relative first step and
        smallest path step (:func:`passivewalk.solvers.continuation.continue_gait`).
    allow_scuff : follow gaits past a mid-swing scuff (``Options.allow_scuff``):
        such gaits get min_clearance < 0 and stable = False instead of ending the
        branch, so stability maps show max|lambda| there too.  Default True.
    """

    # the step-map options' defaults are Options' own
    rtol: float = Options.rtol
    atol: float = Options.atol
    t_max: float = Options.t_max
    max_steps: int = Options.max_steps
    hip_min: float = Options.hip_min
    ground_tol: float = Options.ground_tol
    newton_tol: float = 1e-12
    max_rel_step: float = 0.02
    min_ds: float = 1e-4
    allow_scuff: bool = True

    def __post_init__(self) -> None:
        for name in ("newton_tol", "max_rel_step", "min_ds"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool)
                    and math.isfinite(v) and v > 0):
                raise StudyConfigError(f"solver.{name}: must be a positive number, got {v!r}")
        try:
            self.options()
        except ValueError as exc:
            raise StudyConfigError(f"solver: {exc}") from None
        if not isinstance(self.allow_scuff, bool):
            raise StudyConfigError(f"solver.allow_scuff: must be true or false, got "
                                   f"{self.allow_scuff!r}")

    def options(self) -> Options:
        """The step-map options."""
        return Options(rtol=self.rtol, atol=self.atol, t_max=self.t_max,
                       max_steps=self.max_steps, hip_min=self.hip_min,
                       ground_tol=self.ground_tol, allow_scuff=self.allow_scuff)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class Axis:
    """One grid axis: ``count`` values of parameter ``param`` from ``start`` to
    ``stop`` inclusive (``numpy.linspace``); count 1 gives ``start`` alone."""

    param: str
    start: float
    stop: float
    count: int

    def values(self) -> tuple[float, ...]:
        return tuple(float(v) for v in np.linspace(self.start, self.stop, self.count))

    def as_dict(self) -> dict[str, Any]:
        return {"param": self.param, "start": self.start, "stop": self.stop,
                "count": self.count}


@dataclass(frozen=True)
class Seed:
    """A preset, optionally with parameters changed (``changes``: sorted name/value pairs)."""

    preset: str
    changes: tuple[tuple[str, float], ...] = ()

    def parameters(self) -> Parameters:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ParameterWarning)
            return get_preset(self.preset).params.replace(**dict(self.changes))

    def as_dict(self) -> dict[str, Any]:
        return {"preset": self.preset, "set": dict(self.changes)}


@dataclass(frozen=True)
class Target:
    """A point on a branch: grid indices (None where not applicable), the 13
    parameter values (possibly invalid) and a label for messages."""

    col: int | None
    row: int | None
    values: Mapping[str, float]
    label: str


@dataclass(frozen=True)
class Study:
    """A seed gait and an optional 2-D grid (``axes``: () or (first, second))."""

    name: str
    seed: Seed
    axes: tuple[Axis, ...] = ()
    solver: SolverSettings = field(default_factory=SolverSettings)
    description: str = ""

    @property
    def has_grid(self) -> bool:
        return len(self.axes) == 2

    @property
    def n_cols(self) -> int:
        """Number of column jobs (first-axis count; 1 without a grid)."""
        return self.axes[0].count if self.has_grid else 1

    @property
    def n_rows(self) -> int:
        return self.axes[1].count if self.has_grid else 1

    def to_dict(self, *, description: bool = False) -> dict[str, Any]:
        """JSON-ready description of the computation (round-trips through
        :meth:`from_dict`); the free-text description only if asked for, so that
        editing it changes neither the config hash nor the jobs' parameters."""
        d = {"name": self.name, "seed": self.seed.as_dict(),
             "grid": [a.as_dict() for a in self.axes], "solver": self.solver.as_dict()}
        if description:
            d["description"] = self.description
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Study":
        d = dict(d)
        return _parse_study(d.pop("name"), d, {})

    @property
    def config_hash(self) -> str:
        """sha256 of the study's canonical description (seed, grid, solver) and the
        dataset format: equal hashes mean the same computation."""
        from passivewalk.dataset import FORMAT_VERSION
        return config_hash({"study": self.to_dict(), "format_version": FORMAT_VERSION})

    def seed_values(self) -> dict[str, float]:
        return self.seed.parameters().as_dict()

    def spine_target(self, col: int) -> Target:
        a = self.axes[0]
        v = self.seed_values()
        v[a.param] = a.values()[col]
        return Target(col, None, v, f"col={col} ({a.param}={v[a.param]:.6g})")

    def grid_target(self, col: int, row: int) -> Target:
        a, b = self.axes
        v = self.seed_values()
        v[a.param] = a.values()[col]
        v[b.param] = b.values()[row]
        return Target(col, row, v, f"col={col} row={row} ({a.param}={v[a.param]:.6g}, "
                                   f"{b.param}={v[b.param]:.6g})")


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise StudyConfigError(f"{where}: must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise StudyConfigError(f"{where}: must be finite, got {value!r}")
    return v


def _check_keys(where: str, d: Mapping[str, Any], allowed: Sequence[str]) -> None:
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise StudyConfigError(f"{where}: unknown key {unknown[0]!r} (allowed: "
                               f"{', '.join(allowed)})")


def _parse_study(name: str, d: Mapping[str, Any], solver: Mapping[str, Any]) -> Study:
    where = f"studies.{name}"
    if not isinstance(name, str) or not name or not name[0].isalpha() \
            or not set(name) <= _NAME_CHARS:
        raise StudyConfigError(f"{where}: study names must start with a letter and contain "
                               "only letters, digits, '_' and '-'")
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping")
    _check_keys(where, d, ("description", "seed", "grid", "solver"))
    own = d.get("solver") or {}
    for w, s in (("solver", solver), (f"{where}.solver", own)):
        if not isinstance(s, Mapping):
            raise StudyConfigError(f"{w}: must be a mapping")
        _check_keys(w, s, list(SolverSettings.__dataclass_fields__))
    try:
        settings = SolverSettings(**{**solver, **own})
    except StudyConfigError as exc:
        raise StudyConfigError(f"{where}: {exc}") from None
    seed_d = d.get("seed")
    if not isinstance(seed_d, Mapping):
        raise StudyConfigError(f"{where}.seed: required mapping with key 'preset'")
    _check_keys(f"{where}.seed", seed_d, ("preset", "set"))
    preset = seed_d.get("preset")
    if preset not in PRESETS:
        raise StudyConfigError(f"{where}.seed.preset: unknown preset {preset!r}; known: "
                               f"{', '.join(sorted(PRESETS))}")
    changes = seed_d.get("set") or {}
    if not isinstance(changes, Mapping):
        raise StudyConfigError(f"{where}.seed.set: must be a mapping NAME: VALUE")
    for k in changes:
        if k not in PARAM_NAMES:
            raise StudyConfigError(f"{where}.seed.set: unknown parameter {k!r}; known: "
                                   f"{', '.join(PARAM_NAMES)}")
    seed = Seed(preset, tuple(sorted((k, _number(f"{where}.seed.set.{k}", v))
                                     for k, v in changes.items())))
    try:
        seed.parameters()
    except ParameterError as exc:
        raise StudyConfigError(f"{where}.seed: invalid seed parameters: {exc}") from None
    grid = d.get("grid") or []
    if not isinstance(grid, Sequence) or isinstance(grid, str) or len(grid) not in (0, 2):
        raise StudyConfigError(f"{where}.grid: must list exactly two axes "
                               "(param, start, stop, count)")
    axes = []
    for k, ax in enumerate(grid):
        aw = f"{where}.grid[{k}]"
        if not isinstance(ax, Mapping):
            raise StudyConfigError(f"{aw}: must be a mapping with param, start, stop, count")
        _check_keys(aw, ax, ("param", "start", "stop", "count"))
        for key in ("param", "start", "stop", "count"):
            if key not in ax:
                raise StudyConfigError(f"{aw}: missing key {key!r}")
        param = ax["param"]
        if param not in PARAM_NAMES:
            raise StudyConfigError(f"{aw}.param: unknown parameter {param!r}; known: "
                                   f"{', '.join(PARAM_NAMES)}")
        start = _number(f"{aw}.start", ax["start"])
        stop = _number(f"{aw}.stop", ax["stop"])
        count = ax["count"]
        if isinstance(count, bool) or not isinstance(count, int):
            raise StudyConfigError(f"{aw}.count: must be an integer, got {count!r}")
        if count < 1:
            raise StudyConfigError(f"{aw}.count: must be >= 1, got {count}")
        if stop < start:
            raise StudyConfigError(f"{aw} ({param}): stop {stop:g} < start {start:g}")
        if count > 1 and stop == start:
            raise StudyConfigError(f"{aw} ({param}): stop equals start but count is {count}; "
                                   "use count 1 for a single value")
        axes.append(Axis(param, start, stop, count))
    if len(axes) == 2 and axes[0].param == axes[1].param:
        raise StudyConfigError(f"{where}.grid: both axes vary {axes[0].param!r}; "
                               "choose two different parameters")
    desc = d.get("description", "")
    if not isinstance(desc, str):
        raise StudyConfigError(f"{where}.description: must be a string")
    return Study(name, seed, tuple(axes), settings, desc)


def load_studies(config: Mapping[str, Any]) -> dict[str, Study]:
    """Parse and check a workflow config's ``studies`` (and ``solver``) section.

    Raises :class:`StudyConfigError` naming the problem: unknown preset or
    parameter, stop < start, count < 1, the same parameter on both axes, invalid
    seed parameters, unknown keys.  Grid points whose parameters are invalid are
    not an error: they become rows with status ``invalid_parameters``.
    """
    if not isinstance(config, Mapping):
        raise StudyConfigError("config: must be a mapping")
    _check_keys("config", config, ("studies", "solver", "reproduce", "figures", "basins",
                                   "rays", "gaits"))
    studies = config.get("studies")
    if not isinstance(studies, Mapping) or not studies:
        raise StudyConfigError("studies: at least one study is required")
    solver = config.get("solver") or {}
    out = {str(name): _parse_study(name, d, solver) for name, d in studies.items()}
    reproduce_studies(config, out)
    load_basins(config, out)
    load_rays(config, out)
    load_gaits(config, out)
    return out


def reproduce_studies(config: Mapping[str, Any], studies: Mapping[str, Study]) -> list[str]:
    """The study names listed under ``reproduce`` (checked: each must be a study
    without grid whose seed is an unchanged preset)."""
    names = config.get("reproduce") or []
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise StudyConfigError("reproduce: must be a list of study names")
    for n in names:
        if n not in studies:
            raise StudyConfigError(f"reproduce: {n!r} is not a study; studies: "
                                   f"{', '.join(studies)}")
        s = studies[n]
        if s.has_grid or s.seed.changes:
            raise StudyConfigError(f"reproduce: study {n!r} must have no grid and an "
                                   "unchanged preset as its seed (it is compared with the "
                                   "published gait)")
    return list(names)


#: Basin-slice names that would collide with other files in results/basins/.
RESERVED_BASIN_NAMES = ("summary",)

#: State coordinates a basin slice can perturb (theta_sw is solved from the
#: section constraint h_sw = 0, see :mod:`passivewalk.analyses.basin`).
SLICE_COORDS = tuple(n for n in STATE_NAMES if n != "theta_sw")


@dataclass(frozen=True)
class SliceAxis:
    """Perturbations of one state coordinate of q*: ``count`` values from ``start``
    to ``stop`` (``numpy.linspace``; rad or rad/sqrt(l/g))."""

    coord: str
    start: float
    stop: float
    count: int

    def as_dict(self) -> dict[str, Any]:
        return {"coord": self.coord, "start": self.start, "stop": self.stop,
                "count": self.count}


def _spec_from_dict(d: Mapping[str, Any], parse):
    """A basin/ray spec back from its ``to_dict`` (as passed to a job), re-validated."""
    d = dict(d)
    name = d.pop("name")
    if d.get("conv_tol") is None:
        d.pop("conv_tol", None)
    return parse(name, d, {d["study"]})


def _spec_hash(kind: str, spec: dict) -> str:
    from passivewalk.dataset import FORMAT_VERSION
    return config_hash({kind: spec, "format_version": FORMAT_VERSION})


@dataclass(frozen=True)
class BasinSpec:
    """A basin slice of a study's seed gait over two state coordinates.

    n_steps : steps iterated per cell.  conv_tol : max-norm distance to q* that
    counts as converged (None: :func:`passivewalk.analyses.basin.default_conv_tol`).
    """

    name: str
    study: str
    a: SliceAxis
    b: SliceAxis
    n_steps: int = 80
    conv_tol: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "study": self.study, "a": self.a.as_dict(),
                "b": self.b.as_dict(), "n_steps": self.n_steps, "conv_tol": self.conv_tol}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "BasinSpec":
        return _spec_from_dict(d, _parse_basin)

    @property
    def config_hash(self) -> str:
        return _spec_hash("basin", self.to_dict())


def _parse_basin(name: str, d: Mapping[str, Any], studies) -> BasinSpec:
    where = f"basins.{name}"
    _check_name(where, name, "basin")
    if name in RESERVED_BASIN_NAMES:
        raise StudyConfigError(f"{where}: the name {name!r} is reserved "
                               f"(results/basins/{name}.parquet is the basins' summary)")
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping")
    _check_keys(where, d, ("description", "study", "a", "b", "n_steps", "conv_tol"))
    study = d.get("study")
    if study not in studies:
        raise StudyConfigError(f"{where}.study: {study!r} is not a study; studies: "
                               f"{', '.join(studies)}")
    axes = []
    for key in ("a", "b"):
        aw = f"{where}.{key}"
        ax = d.get(key)
        if not isinstance(ax, Mapping):
            raise StudyConfigError(f"{aw}: required mapping with coord, start, stop, count")
        _check_keys(aw, ax, ("coord", "start", "stop", "count"))
        for k in ("coord", "start", "stop", "count"):
            if k not in ax:
                raise StudyConfigError(f"{aw}: missing key {k!r}")
        if ax["coord"] not in SLICE_COORDS:
            raise StudyConfigError(f"{aw}.coord: {ax['coord']!r} cannot be perturbed; choose "
                                   f"one of {', '.join(SLICE_COORDS)} (theta_sw is solved "
                                   "from the section constraint)")
        start, stop = _number(f"{aw}.start", ax["start"]), _number(f"{aw}.stop", ax["stop"])
        count = ax["count"]
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise StudyConfigError(f"{aw}.count: must be an integer >= 1, got {count!r}")
        if stop < start:
            raise StudyConfigError(f"{aw} ({ax['coord']}): stop {stop:g} < start {start:g}")
        axes.append(SliceAxis(ax["coord"], start, stop, count))
    if axes[0].coord == axes[1].coord:
        raise StudyConfigError(f"{where}: a and b both perturb {axes[0].coord!r}")
    n_steps = d.get("n_steps", 80)
    if isinstance(n_steps, bool) or not isinstance(n_steps, int) or n_steps < 1:
        raise StudyConfigError(f"{where}.n_steps: must be an integer >= 1, got {n_steps!r}")
    conv_tol = d.get("conv_tol")
    if conv_tol is not None:
        conv_tol = _number(f"{where}.conv_tol", conv_tol)
        if conv_tol <= 0:
            raise StudyConfigError(f"{where}.conv_tol: must be > 0, got {conv_tol}")
    return BasinSpec(name, study, axes[0], axes[1], n_steps, conv_tol)


def load_basins(config: Mapping[str, Any], studies: Mapping[str, Study]) -> dict[str, BasinSpec]:
    """The config's ``basins`` section (slices of studies' seed gaits), checked."""
    basins = config.get("basins") or {}
    if not isinstance(basins, Mapping):
        raise StudyConfigError("basins: must be a mapping of names to slices")
    return {str(n): _parse_basin(n, d, studies) for n, d in basins.items()}


def _integer(where: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise StudyConfigError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _positive(where: str, value: Any) -> float:
    v = _number(where, value)
    if v <= 0:
        raise StudyConfigError(f"{where}: must be > 0, got {value!r}")
    return v


@dataclass(frozen=True)
class RaySpec:
    """Basin radii of a study's seed gait along ``k`` random rays
    (:func:`passivewalk.analyses.basin.ray_radii`), computed in batches of ``batch_size``
    rays, one job each: batch i holds rays i*batch_size ... (ray_offset =
    i*batch_size), so the batches together are exactly the k rays of one
    ``ray_radii(k=k, seed=seed)`` call.  r_max, n_samples, n_bisect, n_steps,
    conv_tol: as in ``ray_radii`` (conv_tol None: the gait's default tolerance).
    """

    name: str
    study: str
    k: int = 64
    batch_size: int = 32
    seed: int = 0
    r_max: float = 0.6
    n_samples: int = 24
    n_bisect: int = 6
    n_steps: int = 80
    conv_tol: float | None = None

    @property
    def n_batches(self) -> int:
        return -(-self.k // self.batch_size)

    def batch(self, i: int) -> tuple[int, int]:
        """(ray_offset, number of rays) of batch ``i``."""
        if not 0 <= int(i) < self.n_batches:
            raise ValueError(f"rays {self.name}: batch must be in 0..{self.n_batches - 1}, "
                             f"got {i}")
        offset = int(i) * self.batch_size
        return offset, min(self.batch_size, self.k - offset)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "RaySpec":
        return _spec_from_dict(d, _parse_rays)

    @property
    def config_hash(self) -> str:
        return _spec_hash("rays", self.to_dict())


def _check_name(where: str, name: Any, what: str) -> None:
    if not isinstance(name, str) or not name or not name[0].isalpha() \
            or not set(name) <= _NAME_CHARS:
        raise StudyConfigError(f"{where}: {what} names must start with a letter and contain "
                               "only letters, digits, '_' and '-'")


def _parse_rays(name: str, d: Mapping[str, Any], studies) -> RaySpec:
    where = f"rays.{name}"
    _check_name(where, name, "ray-set")
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping")
    _check_keys(where, d, ("description", "study", "k", "batch_size", "seed", "r_max",
                           "n_samples", "n_bisect", "n_steps", "conv_tol"))
    if d.get("study") not in studies:
        raise StudyConfigError(f"{where}.study: {d.get('study')!r} is not a study; studies: "
                               f"{', '.join(studies)}")
    dflt = RaySpec(name, d["study"])
    k = _integer(f"{where}.k", d.get("k", dflt.k), 1)
    batch_size = _integer(f"{where}.batch_size", d.get("batch_size", min(k, dflt.batch_size)), 1)
    seed = _integer(f"{where}.seed", d.get("seed", dflt.seed), 0)
    r_max = _positive(f"{where}.r_max", d.get("r_max", dflt.r_max))
    n_samples = _integer(f"{where}.n_samples", d.get("n_samples", dflt.n_samples), 1)
    n_bisect = _integer(f"{where}.n_bisect", d.get("n_bisect", dflt.n_bisect), 0)
    n_steps = _integer(f"{where}.n_steps", d.get("n_steps", dflt.n_steps), 1)
    conv_tol = d.get("conv_tol")
    if conv_tol is not None:
        conv_tol = _positive(f"{where}.conv_tol", conv_tol)
    return RaySpec(name, d["study"], k, batch_size, seed, r_max, n_samples, n_bisect, n_steps,
                   conv_tol)


def load_rays(config: Mapping[str, Any], studies: Mapping[str, Study]) -> dict[str, RaySpec]:
    """The config's ``rays`` section (basin radii of studies' seed gaits), checked."""
    rays = config.get("rays") or {}
    if not isinstance(rays, Mapping):
        raise StudyConfigError("rays: must be a mapping of names to ray sets")
    return {str(n): _parse_rays(n, d, studies) for n, d in rays.items()}


#: Perturbations of the default decay figure (``gaits.<study>.decay.perturbations``).
DEFAULT_DECAY = ((("psi", 0.002),), (("theta_st", 0.01),), (("dphi", 0.01),))


@dataclass(frozen=True)
class GaitFigures:
    """Figures of a study's seed gait: the paper's Fig. 2 over ``steps`` steps,
    its eigenvalues, the decay of ``perturbations`` of q* (each a tuple of
    (coordinate, delta) pairs; rad or rad/sqrt(l/g)) over ``decay_steps`` steps
    (:func:`passivewalk.analyses.basin.perturbation_decay`), and an animation of
    ``animation_steps`` steps at ``fps`` frames per second (one step per second)."""

    study: str
    steps: int = 2
    decay_steps: int = 60
    perturbations: tuple[tuple[tuple[str, float], ...], ...] = DEFAULT_DECAY
    animation_steps: int = 6
    fps: int = 15

    def to_dict(self) -> dict[str, Any]:
        return {"study": self.study, "steps": self.steps, "decay_steps": self.decay_steps,
                "perturbations": [dict(p) for p in self.perturbations],
                "animation_steps": self.animation_steps, "fps": self.fps}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "GaitFigures":
        return cls(d["study"], int(d["steps"]), int(d["decay_steps"]),
                   tuple(tuple(sorted((str(k), float(v)) for k, v in p.items()))
                         for p in d["perturbations"]),
                   int(d["animation_steps"]), int(d["fps"]))

    @staticmethod
    def label(perturbation: Sequence[tuple[str, float]]) -> str:
        """E.g. ``"psi+0.002"`` or ``"psi+0.002, dphi-0.01"``."""
        return ", ".join(f"{c}{v:+g}" for c, v in perturbation)


def _parse_gait(name: str, d: Any, studies) -> GaitFigures:
    where = f"gaits.{name}"
    if name not in studies:
        raise StudyConfigError(f"{where}: {name!r} is not a study; studies: "
                               f"{', '.join(studies)}")
    d = {} if d is None else d
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping (or empty for the defaults)")
    _check_keys(where, d, ("steps", "decay", "animation"))
    dflt = GaitFigures(name)
    steps = _integer(f"{where}.steps", d.get("steps", dflt.steps), 1)
    decay = d.get("decay") or {}
    if not isinstance(decay, Mapping):
        raise StudyConfigError(f"{where}.decay: must be a mapping with n_steps, perturbations")
    _check_keys(f"{where}.decay", decay, ("n_steps", "perturbations"))
    decay_steps = _integer(f"{where}.decay.n_steps", decay.get("n_steps", dflt.decay_steps), 1)
    perts = decay.get("perturbations")
    if perts is None:
        perturbations = dflt.perturbations
    else:
        if isinstance(perts, (str, Mapping)) or not isinstance(perts, Sequence) or not perts:
            raise StudyConfigError(f"{where}.decay.perturbations: must be a non-empty list of "
                                   "mappings COORD: DELTA")
        out = []
        for i, pert in enumerate(perts):
            pw = f"{where}.decay.perturbations[{i}]"
            if not isinstance(pert, Mapping) or not pert:
                raise StudyConfigError(f"{pw}: must be a non-empty mapping COORD: DELTA")
            for c in pert:
                if c not in SLICE_COORDS:
                    raise StudyConfigError(f"{pw}: {c!r} cannot be perturbed; choose from "
                                           f"{', '.join(SLICE_COORDS)}")
            out.append(tuple(sorted((c, _number(f"{pw}.{c}", v)) for c, v in pert.items())))
        perturbations = tuple(out)
    anim = d.get("animation") or {}
    if not isinstance(anim, Mapping):
        raise StudyConfigError(f"{where}.animation: must be a mapping with steps, fps")
    _check_keys(f"{where}.animation", anim, ("steps", "fps"))
    a_steps = _integer(f"{where}.animation.steps", anim.get("steps", dflt.animation_steps), 1)
    fps = _integer(f"{where}.animation.fps", anim.get("fps", dflt.fps), 1)
    return GaitFigures(name, steps, decay_steps, perturbations, a_steps, fps)


def load_gaits(config: Mapping[str, Any],
               studies: Mapping[str, Study]) -> dict[str, GaitFigures]:
    """The config's ``gaits`` section (figures of studies' seed gaits), checked."""
    gaits = config.get("gaits") or {}
    if not isinstance(gaits, Mapping):
        raise StudyConfigError("gaits: must be a mapping of study names to figure settings")
    return {str(n): _parse_gait(n, d, studies) for n, d in gaits.items()}


def code_fingerprint() -> str:
    """``<version>+<sha256[:16]>`` of the source of :data:`CORE_MODULES`."""
    h = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for name in CORE_MODULES:
        p = here / f"{name}.py"
        h.update(name.encode() + b"\0")
        h.update(p.read_bytes() if p.exists() else b"")
    return f"{__version__}+{h.hexdigest()[:16]}"


def study_metadata(study: Study, kind: str, col: int | None = None) -> dict[str, Any]:
    """Provenance stored in each file: no timestamps (reproducible content)."""
    from passivewalk.dataset import FORMAT_VERSION
    md = {"format": "passivewalk-gaits", "format_version": FORMAT_VERSION, "kind": kind,
          "study": study.name, "config_hash": study.config_hash,
          "study_config": study.to_dict(), "tolerances": study.solver.as_dict(),
          "package_version": __version__, "code_hash": code_fingerprint()}
    if col is not None:
        md["col"] = int(col)
    md.update(git_info())
    return md


# --- rows -----------------------------------------------------------------------

def _record(study: Study, target: Target, fp: FixedPointResult | None, status: str,
            reason: str, *, steps: int = 0, seconds: float = 0.0) -> dict[str, Any]:
    rec: dict[str, Any] = {"study": study.name, "col": target.col, "row": target.row}
    rec.update({n: float(target.values[n]) for n in PARAM_NAMES})
    ok = fp is not None and fp.success and status == "ok"
    if ok:
        rec.update({n: float(v) for n, v in zip(STATE_NAMES, fp.state)})
        rec["period"] = fp.period
        rec["residual"] = fp.residual
        rec["min_clearance"] = fp.min_clearance
        rec["min_normal_force"] = fp.min_normal_force
        ev = fp.eigenvalues
        if ev is not None:
            rec["max_abs_eigenvalue"] = fp.max_abs_eigenvalue
            for k in range(N_EIG):
                rec[f"eig_abs_{k}"] = float(np.abs(ev[k]))
                rec[f"eig_re_{k}"] = float(ev[k].real)
                rec[f"eig_im_{k}"] = float(ev[k].imag)
    rec["stable"] = bool(ok and fp.stable)
    rec["status"] = status
    rec["reason"] = reason
    rec["iterations"] = int(fp.iterations) if fp is not None else 0
    rec["continuation_steps"] = int(steps)
    rec["seconds"] = float(seconds)
    return rec


def _state_of(rec: Mapping[str, Any]) -> np.ndarray:
    return np.array([rec[n] for n in STATE_NAMES], dtype=float)


def _params_of(rec: Mapping[str, Any]) -> Parameters:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return Parameters(**{n: rec[n] for n in PARAM_NAMES})


def _describe(rec: Mapping[str, Any]) -> str:
    if rec["status"] == "ok":
        return (f"ok  max|lambda|={rec['max_abs_eigenvalue']:.6f}  "
                f"{'stable' if rec['stable'] else 'unstable'}  "
                f"{rec['continuation_steps']} steps  {rec['seconds']:.3f} s")
    return f"{rec['status']}: {rec['reason']}"


def follow_branch(study: Study, start_params: Parameters, start_state: np.ndarray,
                  start_label: str, targets: Sequence[Target]) -> list[dict[str, Any]]:
    """Continue a gait through ``targets`` in order; one record per target.

    Each reached gait starts the continuation to the next target.  The first
    target that cannot be reached (or has invalid parameters) gets the reason;
    every later target is ``not_reached`` with "branch lost at ..." -- so a
    lost branch is data, never an exception.
    """
    solver = study.solver
    options = solver.options()

    def make(p: Parameters) -> Walker:
        return Walker(p, options)

    p_prev, x_prev, prev_label = start_params, np.asarray(start_state, float), start_label
    lost: str | None = None
    out = []
    for t in targets:
        t0 = time.perf_counter()
        if lost is not None:
            rec = _record(study, t, None, "not_reached", lost)
        else:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ParameterWarning)
                    p = Parameters(**t.values)
            except ParameterError as exc:
                rec = _record(study, t, None, "invalid_parameters", str(exc))
                lost = f"branch lost at {t.label}: invalid parameters there ({exc})"
            else:
                cont = continue_gait(make, p_prev, x_prev, p, max_rel_step=solver.max_rel_step,
                                     min_ds=solver.min_ds, tol=solver.newton_tol)
                dt = time.perf_counter() - t0
                if cont.success:
                    fp = cont.fixed_point
                    rec = _record(study, t, fp, "ok",
                                  f"{fp.reason}; continued from {prev_label} in "
                                  f"{cont.steps} steps", steps=cont.steps, seconds=dt)
                    p_prev, x_prev, prev_label = p, fp.state, t.label
                else:
                    rec = _record(study, t, None, "not_reached",
                                  f"from {prev_label}: {cont.reason}", steps=cont.steps,
                                  seconds=dt)
                    lost = (f"branch lost between {prev_label} and {t.label}: "
                            f"{cont.reason}")
        rec["seconds"] = time.perf_counter() - t0
        log.info("%s: %s", t.label, _describe(rec))
        out.append(rec)
    return out


def _split(values: Sequence[float], v0: float) -> tuple[list[int], list[int]]:
    """Indices going up from v0 (values >= v0, ascending) and down (values < v0,
    descending): the two outward branches from v0."""
    up = [k for k, v in enumerate(values) if v >= v0]
    down = [k for k, v in enumerate(values) if v < v0][::-1]
    return up, down


def _run_branches(study: Study, p0: Parameters, x0: np.ndarray, label: str,
                  branches: Sequence[Sequence[Target]], threads: int) -> list[dict]:
    branches = [b for b in branches if b]
    n = max(1, min(int(threads), len(branches)))
    if n == 1:
        results = [follow_branch(study, p0, x0, label, b) for b in branches]
    else:
        from joblib import Parallel, delayed
        # Threads: the compiled step map releases the GIL; each branch is an
        # independent sequence of computations, so results do not depend on n.
        results = Parallel(n_jobs=n, backend="threading")(
            delayed(follow_branch)(study, p0, x0, label, b) for b in branches)
    return [r for res in results for r in res]


def solve_seed(study: Study) -> dict[str, Any]:
    """The seed gait as one record (``col`` = ``row`` = None).

    Newton from the preset's printed q*; if the seed changes parameters,
    continuation from the preset's gait to them.
    """
    pre = get_preset(study.seed.preset)
    target = Target(None, None, study.seed_values(), f"seed ({study.seed.preset}"
                    + "".join(f", {k}={v:g}" for k, v in study.seed.changes) + ")")
    solver = study.solver
    t0 = time.perf_counter()
    if not study.seed.changes:
        fp = find_fixed_point(Walker(pre.params, solver.options()), pre.state,
                              tol=solver.newton_tol)
        rec = _record(study, target, fp, "ok" if fp.success else fp.status,
                      fp.reason if fp.success else
                      f"no gait from the preset's printed q*: {fp.reason}")
    else:
        [rec] = follow_branch(study, pre.params, np.asarray(pre.state, float),
                              f"preset {pre.name}", [target])
    rec["seconds"] = time.perf_counter() - t0
    log.info("%s: %s", target.label, _describe(rec))
    return rec


def solve_spine(study: Study, seed: Mapping[str, Any], threads: int = 1) -> list[dict]:
    """Spine records (``col`` = 0..n_cols-1, ``row`` None), continued from the seed
    along the first grid parameter, both directions in parallel if threads > 1."""
    if not study.has_grid:
        raise ValueError(f"study {study.name!r} has no grid, hence no spine")
    a = study.axes[0]
    targets = [study.spine_target(i) for i in range(a.count)]
    if seed["status"] != "ok":
        why = f"no seed gait: {seed['status']}: {seed['reason']}"
        return [_record(study, t, None, "not_reached", why) for t in targets]
    up, down = _split(a.values(), float(seed[a.param]))
    recs = _run_branches(study, _params_of(seed), _state_of(seed), "the seed",
                         [[targets[i] for i in up], [targets[i] for i in down]], threads)
    return sorted(recs, key=lambda r: r["col"])


def solve_column(study: Study, col: int, source: Mapping[str, Any],
                 threads: int = 1) -> list[dict]:
    """Records of grid column ``col`` (rows 0..n_rows-1), continued from the spine
    record ``source`` along the second grid parameter, both directions.

    For a study without a grid, ``source`` is the seed and the one record is
    the seed at ``col`` = ``row`` = 0.
    """
    if not study.has_grid:
        if col != 0:
            raise ValueError(f"study {study.name!r} has no grid: only col 0 exists")
        rec = dict(source)
        rec.update(study=study.name, col=0, row=0)
        return [rec]
    if not 0 <= col < study.n_cols:
        raise ValueError(f"study {study.name!r}: col must be in 0..{study.n_cols - 1}, "
                         f"got {col}")
    if source.get("col") != col:
        raise ValueError(f"spine record is for col {source.get('col')}, not {col}")
    b = study.axes[1]
    targets = [study.grid_target(col, j) for j in range(b.count)]
    if source["status"] != "ok":
        why = f"no spine gait at col={col}: {source['status']}: {source['reason']}"
        return [_record(study, t, None, "not_reached", why) for t in targets]
    up, down = _split(b.values(), float(source[b.param]))
    label = f"spine point col={col} ({b.param}={float(source[b.param]):.6g})"
    recs = _run_branches(study, _params_of(source), _state_of(source), label,
                         [[targets[j] for j in up], [targets[j] for j in down]], threads)
    return sorted(recs, key=lambda r: r["row"])


def aggregate_records(study: Study, parts: Sequence[tuple[int, Sequence[Mapping]]]
                      ) -> list[dict]:
    """All grid records of a study sorted by (col, row); checks completeness
    (every grid point exactly once) and raises ValueError otherwise."""
    recs = []
    for col, rows in parts:
        for r in rows:
            r = dict(r)
            r.update(study=study.name, col=int(col))
            recs.append(r)
    recs.sort(key=lambda r: (r["col"], r["row"]))
    keys = [(r["col"], r["row"]) for r in recs]
    want = [(i, j) for i in range(study.n_cols) for j in range(study.n_rows)]
    if keys != want:
        missing = sorted(set(want) - set(keys))
        extra = sorted(set(keys) - set(want))
        raise ValueError(f"study {study.name!r}: grid incomplete or duplicated "
                         f"(missing {missing[:5]}, unexpected {extra[:5]}, "
                         f"{len(keys)} rows for {len(want)} points)")
    return recs


def reproduction_rows(study: Study, record: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The study's gait beside the preset's published values (quantity, paper,
    ours, difference, bound, ok), with the bounds of :mod:`passivewalk.analyses.reproduce`."""
    from passivewalk.analyses.reproduce import BOUNDS
    pre = get_preset(study.seed.preset)
    ok_status = record["status"] == "ok"
    items = [(n, p, record.get(n), BOUNDS["state"]) for n, p in zip(STATE_NAMES, pre.state)]
    items.append(("period", pre.period, record.get("period"), BOUNDS["period"]))
    items.append(("max_abs_eigenvalue", pre.max_abs_eigenvalue,
                  record.get("max_abs_eigenvalue"), BOUNDS["max_abs_eigenvalue"]))
    rows = []
    for name, paper, ours, bound in items:
        ours_f = float(ours) if ours is not None else float("nan")
        diff = ours_f - float(paper)
        rows.append({"study": study.name, "preset": pre.name, "quantity": name,
                     "paper": float(paper), "ours": ours_f, "difference": diff,
                     "bound": bound, "ok": bool(ok_status and abs(diff) <= bound)})
    return rows


def warm_cache() -> dict[str, Any]:
    """Compile (or load from numba's on-disk cache) every kernel the studies use:
    step map, exact Jacobian, batch step map, a fixed point and a continuation."""
    t0 = time.perf_counter()
    pre = get_preset("coleman2001")
    w = Walker(pre.params, Options())
    x = np.asarray(pre.state, float)
    w.step(x)
    w.step_jacobian(x)
    w.step_many(np.vstack([x, x]), threads=1)
    fp = find_fixed_point(w, x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        p1 = pre.params.replace(alpha=pre.params.alpha + 1e-3)
    cont = continue_gait(lambda p: Walker(p, Options()), pre.params, fp.state, p1)
    extra = {}
    try:  # the basin kernel (iterate_batch), through its public entry point
        from passivewalk.analyses.basin import classify_states
        out = classify_states(np.vstack([fp.state, fp.state]), pre.params, fp.state,
                              n_steps=2, conv_tol=1e-8, threads=1)
        extra["basin"] = str(out["outcome"].iloc[0]) if "outcome" in out else "ok"
    except Exception as exc:  # noqa: BLE001 -- optional; basin jobs compile it then
        log.warning("basin kernel not warmed: %s: %s", type(exc).__name__, exc)
        extra["basin"] = f"not warmed: {type(exc).__name__}"
    secs = time.perf_counter() - t0
    import numba
    return {"package_version": __version__, "code_hash": code_fingerprint(),
            "numba_version": numba.__version__, "numba_cache_dir": numba.config.CACHE_DIR
            or "(beside the package sources)",
            "check": {"fixed_point": fp.status, "continuation": cont.status,
                      "max_abs_eigenvalue": fp.max_abs_eigenvalue, **extra},
            "seconds": secs}


# --- job entry points (called by workflow/scripts) --------------------------------

@contextlib.contextmanager
def job_logging(path: str | None) -> Iterator[logging.Logger]:
    """Send this process's logging (and warnings) to ``path``; log and re-raise
    any exception, so the job's log says why it failed."""
    root = logging.getLogger()
    handler: logging.Handler | None = None
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(path, mode="w")
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        root.addHandler(handler)
    old_level = root.level
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    warnings.simplefilter("ignore", ParameterWarning)
    try:
        yield log
    except BaseException:
        log.exception("job failed")
        raise
    finally:
        logging.captureWarnings(False)
        root.setLevel(old_level)
        if handler is not None:
            root.removeHandler(handler)
            handler.close()


def _job(fn: Callable) -> Callable:
    @functools.wraps(fn)
    def wrapper(*args, log_path: str | None = None, threads: int = 1, **kwargs):
        with job_logging(log_path):
            t0 = time.perf_counter()
            log.info("passivewalk %s (%s), %s, threads=%d", __version__, code_fingerprint(),
                     fn.__name__, threads)
            with thread_count(threads):
                result = fn(*args, threads=threads, **kwargs)
            log.info("done in %.2f s", time.perf_counter() - t0)
            return result
    return wrapper


def _study(spec: Mapping[str, Any] | Study) -> Study:
    return spec if isinstance(spec, Study) else Study.from_dict(spec)


def _write(study: Study, records: Sequence[Mapping], path: str, kind: str,
           col: int | None = None, partitioned: bool = False) -> None:
    table = records_to_table(records, study_metadata(study, kind, col), partitioned=partitioned)
    write_table_atomic(table, path)
    log.info("wrote %d rows to %s", table.num_rows, path)


def _checked_table(path: str, study: Study, kind: str):
    """A study's file of ``kind``; an error if it was written for another config."""
    table = read_table(path)
    md = read_metadata(table)
    if md.get("config_hash") != study.config_hash or md.get("kind") != kind:
        raise ValueError(f"{path}: written for another configuration or kind "
                         f"({md.get('kind')}, hash {md.get('config_hash')}); rerun it")
    return table


def _read_records(path: str, study: Study, kind: str) -> list[dict]:
    return _checked_table(path, study, kind).to_pylist()


@_job
def run_warm_cache(output: str, *, threads: int = 1) -> None:
    """Warm numba's cache; write a small JSON report to ``output``."""
    info = warm_cache()
    log.info("cache warm: %s", info)
    tmp = Path(output)
    tmp.parent.mkdir(parents=True, exist_ok=True)
    part = tmp.with_name(f".{tmp.name}.tmp")
    part.write_text(json.dumps(info, indent=2, sort_keys=True) + "\n")
    part.replace(tmp)


@_job
def run_seed(spec: Mapping[str, Any] | Study, output: str, *, threads: int = 1) -> None:
    """Seed job: one record to ``output`` (Parquet)."""
    study = _study(spec)
    _write(study, [solve_seed(study)], output, "seed")


@_job
def run_spine(spec: Mapping[str, Any] | Study, seed: str, output: str, *,
              threads: int = 1) -> None:
    """Spine job: read the seed file, continue along the first axis, write the spine."""
    study = _study(spec)
    [seed_rec] = _read_records(seed, study, "seed")
    _write(study, solve_spine(study, seed_rec, threads), output, "spine")


@_job
def run_column(spec: Mapping[str, Any] | Study, col: int, source: str, output: str, *,
               threads: int = 1) -> None:
    """Column job: read the spine (or, without a grid, the seed), write the
    column's part file of the hive dataset (no ``study``/``col`` columns)."""
    study = _study(spec)
    col = int(col)
    if study.has_grid:
        recs = _read_records(source, study, "spine")
        src = [r for r in recs if r["col"] == col]
        if len(src) != 1:
            raise ValueError(f"{source}: no single spine record for col {col}")
        rows = solve_column(study, col, src[0], threads)
    else:
        [seed_rec] = _read_records(source, study, "seed")
        rows = solve_column(study, col, seed_rec, threads)
    n_ok = sum(r["status"] == "ok" for r in rows)
    n_stable = sum(bool(r["stable"]) for r in rows)
    log.info("col %d: %d rows, %d gaits, %d stable", col, len(rows), n_ok, n_stable)
    _write(study, rows, output, "column", col=col, partitioned=True)


@_job
def run_aggregate(spec: Mapping[str, Any] | Study, parts: Sequence[str], output: str, *,
                  threads: int = 1) -> None:
    """Aggregate job: every part of a study into one file sorted by (col, row)."""
    study = _study(spec)
    loaded = []
    for p in parts:
        table = read_table(p)
        md = read_metadata(table)
        if md.get("config_hash") != study.config_hash or md.get("kind") != "column":
            raise ValueError(f"{p}: written for another configuration; rerun it")
        loaded.append((int(md["col"]), table.to_pylist()))
    recs = aggregate_records(study, loaded)
    _write(study, recs, output, "aggregate")


@_job
def run_reproduction(spec: Mapping[str, Any] | Study, aggregate: str, output: str, *,
                     threads: int = 1) -> None:
    """Reproduction job: the study's gait vs the published values, as CSV."""
    import pandas as pd
    study = _study(spec)
    recs = _read_records(aggregate, study, "aggregate")
    rows = reproduction_rows(study, recs[0])
    for r in rows:
        log.info("%-18s paper %.7f ours %.10f diff %+.2e (bound %.0e) %s", r["quantity"],
                 r["paper"], r["ours"], r["difference"], r["bound"], "ok" if r["ok"] else "NO")
    Path(output).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(output).with_name(f".{Path(output).name}.tmp")
    pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.12g", lineterminator="\n")
    tmp.replace(output)


# --- figures ----------------------------------------------------------------------

def _figure_targets(outputs) -> tuple[list[Path], Path, tuple[str, ...]]:
    """The outputs (stem.png, stem.svg, ...: one stem), a hidden temporary stem
    beside them and the formats."""
    outs = [Path(o) for o in ([outputs] if isinstance(outputs, (str, Path)) else outputs)]
    if not outs or len({o.with_suffix("") for o in outs}) != 1:
        raise ValueError(f"figure outputs must be one stem in several formats, got {outputs}")
    stem = outs[0].with_suffix("")
    return outs, stem.with_name(f".{stem.name}.tmp"), tuple(o.suffix.lstrip(".") for o in outs)


def _save_figures(outputs, draw: Callable[[Path, tuple[str, ...]], Sequence]) -> list[Path]:
    """``draw(stem, formats)`` writes stem.<format> and returns the paths (as the
    :mod:`passivewalk.presentation.figures` functions do); each is written under a hidden
    temporary name, then renamed onto its output, so no partial figure is left."""
    outs, tmp, formats = _figure_targets(outputs)
    written = draw(tmp, formats)
    if len(written) != len(outs):
        raise RuntimeError(f"expected {len(outs)} figure files, got {written}")
    for w, o in zip(written, outs):
        Path(w).replace(o)
        log.info("wrote %s (%d bytes)", o, o.stat().st_size)
    return outs


def _message_figure(title: str, text: str):
    import textwrap
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.4, 2.0))
    fig.text(0.5, 0.75, title, ha="center", va="center", fontsize=11)
    fig.text(0.5, 0.38, textwrap.fill(text, 90), ha="center", va="center", fontsize=8)
    return fig


def _save_message(outputs, title: str, text: str) -> list[Path]:
    """A figure that only says why there is nothing to draw (e.g. no seed gait)."""
    from passivewalk.presentation.figures import save_figure
    log.warning("%s: %s", title, text)
    outs, tmp, formats = _figure_targets(outputs)
    if formats == ("gif",):                 # an animation: one still frame
        import io
        from PIL import Image
        buf = io.BytesIO()
        _message_figure(title, text).savefig(buf, format="png", dpi=80)
        gif = tmp.with_name(f"{tmp.name}.gif")
        Image.open(io.BytesIO(buf.getvalue())).convert("P").save(gif, format="GIF")
        gif.replace(outs[0])
        return outs
    return _save_figures(outs, lambda stem, fmts: save_figure(_message_figure(title, text),
                                                              stem, fmts))


def _seed_gait(spec: Mapping[str, Any] | Study, seed: str) -> tuple[Study, dict, str | None]:
    """The study, its seed record and, if it has no gait, why (else None)."""
    study = _study(spec)
    [rec] = _read_records(seed, study, "seed")
    why = None if rec["status"] == "ok" else f"no seed gait: {rec['status']}: {rec['reason']}"
    return study, rec, why


def _physical(study: Study) -> Options:
    # A basin probe is physical: a scuff is a fall, whatever the study allows.
    return dataclasses.replace(study.solver.options(), allow_scuff=False)


def _progress(msg: str) -> None:
    log.info("%s", msg)


@_job
def run_stability_map(spec: Mapping[str, Any] | Study, aggregate: str, outputs, *,
                      threads: int = 1) -> None:
    """Figure job: :func:`passivewalk.presentation.figures.plot_stability_map` of a grid study --
    max|lambda| (diverging, centred at 1), step period and least clearance over the
    two grid parameters; no-gait points hatched, the stable region outlined, the
    preset's published gait marked (PNG, SVG, ...: one per output)."""
    from passivewalk.presentation.figures import plot_stability_map
    study = _study(spec)
    frame = _checked_table(aggregate, study, "aggregate").to_pandas()
    if not study.has_grid:
        raise ValueError(f"study {study.name!r} has no grid: no stability map")
    a, b = study.axes
    pre = get_preset(study.seed.preset)
    published = pre.params.as_dict()
    ref = {a.param: published[a.param], b.param: published[b.param]}
    n_ok = int((frame["status"] == "ok").sum())
    n_stable = int(frame["stable"].sum())
    title = (f"{study.name}: {n_stable} stable gaits, {n_ok} gaits, {len(frame) - n_ok} "
             f"points without a gait ({a.count} × {b.count} grid; ★ {pre.name})")
    log.info("%s", title)
    _save_figures(outputs, lambda stem, fmts: plot_stability_map(
        frame, a.param, b.param, stem, reference=ref, title=title, formats=fmts))


def solve_basin(spec: BasinSpec, study: Study, seed: Mapping[str, Any], threads: int = 1):
    """The basin slice of the seed gait (a pandas DataFrame, one row per cell, the
    columns of :func:`passivewalk.analyses.basin.slice_grid`) and its settings (dict).

    Without a seed gait every cell is ``invalid`` with status ``no_gait``."""
    import pandas as pd
    from passivewalk.analyses.basin import slice_grid
    if seed["status"] != "ok":
        rows = [{"i_a": i, "i_b": j, "coord_a": spec.a.coord, "coord_b": spec.b.coord,
                 "delta_a": da, "delta_b": db, "outcome": "invalid", "status": "no_gait",
                 "reason": f"no seed gait: {seed['status']}: {seed['reason']}", "steps": 0}
                for i, da in enumerate(np.linspace(spec.a.start, spec.a.stop, spec.a.count))
                for j, db in enumerate(np.linspace(spec.b.start, spec.b.stop, spec.b.count))]
        return pd.DataFrame(rows), {"conv_tol": spec.conv_tol, "n_steps": spec.n_steps}
    res = slice_grid(_state_of(seed), _params_of(seed), spec.a.coord, (spec.a.start, spec.a.stop),
                     spec.a.count, spec.b.coord, (spec.b.start, spec.b.stop), spec.b.count,
                     n_steps=spec.n_steps, conv_tol=spec.conv_tol,
                     # a basin probe is physical: a scuff is a fall, whatever the study allows
                     options=dataclasses.replace(study.solver.options(), allow_scuff=False),
                     threads=threads, progress=lambda msg: log.info("%s", msg))
    table = res.table.copy()
    table["outcome"] = table["outcome"].astype(str)
    summary = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in res.summary.items()}
    log.info("basin %s: %s", spec.name, summary)
    return table, {"conv_tol": res.conv_tol, "n_steps": res.n_steps, "solve_for": res.solve_for,
                   "summary": summary}


@_job
def run_basin_slice(spec: Mapping[str, Any], study_spec: Mapping[str, Any], seed: str,
                    output: str, *, threads: int = 1) -> None:
    """Basin job: read the study's seed, compute the slice, write Parquet."""
    from passivewalk.dataset import table_from_frame
    basin = BasinSpec.from_dict(spec)
    study = _study(study_spec)
    [seed_rec] = _read_records(seed, study, "seed")
    frame, settings = solve_basin(basin, study, seed_rec, threads)
    md = study_metadata(study, "basin_slice")
    md.update(basin=basin.to_dict(), basin_hash=basin.config_hash, settings=settings)
    write_table_atomic(table_from_frame(frame, md), output)
    log.info("wrote %d cells to %s", len(frame), output)


@_job
def run_basin_figure(table: str, outputs, *, threads: int = 1) -> None:
    """Figure job: :func:`passivewalk.presentation.figures.plot_basin_slice` of a basin table
    (outcome of every cell, steps to converge; PNG, SVG, ...: one per output)."""
    from passivewalk.presentation.figures import plot_basin_slice
    md = read_metadata(table)
    b = md.get("basin", {})
    title = (f"basin slice {b.get('name', '')} of study {md.get('study', '')}"
             if b else None)
    frame = read_table(table).to_pandas()
    _save_figures(outputs, lambda stem, fmts: plot_basin_slice(frame, stem, title=title,
                                                               formats=fmts))


# --- basin radii along rays ------------------------------------------------------

#: Columns of a ray table: those of :func:`passivewalk.analyses.basin.ray_radii`'s ``rays``,
#: the number of regular samples that converged, and status/reason of the ray.
RAY_COLUMNS = ("ray", "radius", "radius_hi", "bounded_by", "censored", "star_shaped",
               "outer_radius", "n_evals", *[f"d_{n}" for n in STATE_NAMES], "radius_maxnorm",
               "n_converged_samples", "status", "reason")


def _ray_reason(ray, samples, r_max: float) -> str:
    if ray.censored:
        return f"censored: every sample up to r_max={r_max:g} converged (radius >= r_max)"
    hit = samples[(samples["ray"] == ray.ray) & (samples["r"] == ray.radius_hi)
                  & (samples["outcome"].astype(str) != "converged")]
    why = str(hit["reason"].iloc[0]) if len(hit) else ""
    text = (f"leaves the basin between r={ray.radius:.6g} and r={ray.radius_hi:.6g}: "
            f"{ray.bounded_by}" + (f" ({why})" if why else ""))
    if not ray.star_shaped:
        text += f"; converges again out to r={ray.outer_radius:.6g} (not star-shaped)"
    return text


def solve_rays(spec: RaySpec, batch: int, study: Study, seed: Mapping[str, Any],
               threads: int = 1):
    """One batch of a ray set: a DataFrame with :data:`RAY_COLUMNS` (one row per
    ray, sorted) and the settings (dict).  Without a seed gait every ray has
    status ``no_gait`` and no radius."""
    import pandas as pd
    from passivewalk.analyses.basin import ray_radii
    offset, count = spec.batch(batch)
    if seed["status"] != "ok":
        why = f"no seed gait: {seed['status']}: {seed['reason']}"
        nan = float("nan")
        frame = pd.DataFrame({c: [nan] * count for c in RAY_COLUMNS})
        frame["ray"] = np.arange(offset, offset + count)
        frame["bounded_by"] = "no_gait"
        frame["censored"] = False
        frame["star_shaped"] = True
        frame["n_evals"] = 0
        frame["n_converged_samples"] = 0
        frame["status"] = "no_gait"
        frame["reason"] = why
        return frame, {"ray_offset": offset}
    res = ray_radii(_state_of(seed), _params_of(seed), k=count, seed=spec.seed,
                    ray_offset=offset, r_max=spec.r_max, n_samples=spec.n_samples,
                    n_bisect=spec.n_bisect, n_steps=spec.n_steps, conv_tol=spec.conv_tol,
                    options=_physical(study), threads=threads, progress=_progress)
    rays, smp = res.rays.copy(), res.samples
    conv = smp[(smp["phase"] == "sample") & (smp["outcome"].astype(str) == "converged")]
    rays["n_converged_samples"] = (conv.groupby("ray").size()
                                   .reindex(rays["ray"], fill_value=0).to_numpy())
    rays["status"] = "ok"
    rays["reason"] = [_ray_reason(r, smp, res.r_max) for r in rays.itertuples(index=False)]
    settings = {"ray_offset": offset, "seed": res.seed, "conv_tol": res.conv_tol,
                "n_steps": res.n_steps, "r_max": res.r_max, "n_samples": spec.n_samples,
                "n_bisect": spec.n_bisect, "solve_for": res.solve_for,
                "coords": list(res.coords), "scales": [float(v) for v in res.scales],
                "n_evaluations": int(len(smp))}
    return rays[list(RAY_COLUMNS)], settings


def _finite_or_none(d: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def rays_summary(rays, n_samples: int) -> dict[str, Any]:
    """Radius statistics of a ray table (:func:`passivewalk.analyses.basin.ray_summary` of the
    rays with a gait) plus ``n_rays``, ``n_no_gait`` and ``converged_fraction``:
    the fraction of the regular samples (r = r_max j / n_samples) that converge."""
    from passivewalk.analyses.basin import ray_summary
    ok = rays[rays["status"] == "ok"]
    out: dict[str, Any] = {"n_rays": int(len(rays)), "n_no_gait": int(len(rays) - len(ok))}
    out.update(ray_summary(ok) if len(ok) else {"k": 0})
    out["converged_fraction"] = (float(ok["n_converged_samples"].sum()) / (len(ok) * n_samples)
                                 if len(ok) else float("nan"))
    return _finite_or_none(out)


@_job
def run_ray_batch(spec: Mapping[str, Any], study_spec: Mapping[str, Any], batch: int,
                  seed: str, output: str, *, threads: int = 1) -> None:
    """Ray job: one batch of a ray set of a study's seed gait, written as Parquet
    (the hive key ``batch`` is in the path, not in the file)."""
    from passivewalk.dataset import table_from_frame
    rays = RaySpec.from_dict(spec)
    study, rec, _ = _seed_gait(study_spec, seed)
    frame, settings = solve_rays(rays, int(batch), study, rec, threads)
    summary = rays_summary(frame, rays.n_samples)
    log.info("rays %s batch %d: %s", rays.name, batch, summary)
    md = study_metadata(study, "ray_batch")
    md.update(rays=rays.to_dict(), rays_hash=rays.config_hash, batch=int(batch),
              settings=settings, summary=summary)
    write_table_atomic(table_from_frame(frame, md), output)
    log.info("wrote %d rays to %s", len(frame), output)


@_job
def run_ray_aggregate(spec: Mapping[str, Any], study_spec: Mapping[str, Any],
                      parts: Sequence[str], output: str, *, threads: int = 1) -> None:
    """Aggregate job: every batch of a ray set into one file sorted by ``ray``
    (with a ``batch`` column), checked complete; the summary in its metadata."""
    import pandas as pd
    from passivewalk.dataset import table_from_frame
    rays = RaySpec.from_dict(spec)
    study = _study(study_spec)
    frames, batches, settings = [], [], {}
    for p in parts:
        table = read_table(p)
        md = read_metadata(table)
        if md.get("rays_hash") != rays.config_hash or md.get("kind") != "ray_batch":
            raise ValueError(f"{p}: written for another ray set; rerun it")
        f = table.to_pandas()
        f.insert(1, "batch", int(md["batch"]))
        frames.append(f)
        batches.append(int(md["batch"]))
        settings = {k: v for k, v in md["settings"].items() if k != "ray_offset"}
    if sorted(batches) != list(range(rays.n_batches)):
        raise ValueError(f"rays {rays.name}: batches {sorted(batches)}, expected "
                         f"0..{rays.n_batches - 1}")
    frame = pd.concat(frames, ignore_index=True).sort_values("ray", kind="mergesort")
    frame = frame.reset_index(drop=True)
    if frame["ray"].tolist() != list(range(rays.k)):
        raise ValueError(f"rays {rays.name}: rays incomplete or duplicated")
    summary = rays_summary(frame, rays.n_samples)
    log.info("rays %s: %s", rays.name, summary)
    md = study_metadata(study, "rays")
    md.update(rays=rays.to_dict(), rays_hash=rays.config_hash, settings=settings,
              summary=summary)
    write_table_atomic(table_from_frame(frame, md), output)
    log.info("wrote %d rays to %s", len(frame), output)


@_job
def run_ray_figure(rays: str, outputs, *, threads: int = 1) -> None:
    """Figure job: :func:`passivewalk.presentation.figures.plot_ray_radii` of a ray set."""
    from passivewalk.presentation.figures import plot_ray_radii
    md = read_metadata(rays)
    frame = read_table(rays).to_pandas()
    ok = frame[frame["status"] == "ok"]
    name = md.get("rays", {}).get("name", "")
    title = f"Basin radii of study {md.get('study', '')}'s gait ({name})"
    if not len(ok):
        _save_message(outputs, title, str(frame["reason"].iloc[0]) if len(frame) else "no rays")
        return
    _save_figures(outputs, lambda stem, fmts: plot_ray_radii(ok, stem, title=title,
                                                             formats=fmts))


# --- the basins' summary -----------------------------------------------------------

def _summary_schema():
    import pyarrow as pa
    s, i, f = pa.string(), pa.int64(), pa.float64()
    return pa.schema([
        ("kind", s), ("name", s), ("study", s), ("source", s), ("config_hash", s),
        ("description", s), ("n", i), ("n_converged", i), ("n_walking", i), ("n_fell", i),
        ("n_invalid", i), ("converged_fraction", f), ("converged_fraction_valid", f),
        ("steps_median", f), ("steps_max", i), ("fell_by_status", s),
        ("radius_min", f), ("radius_q10", f), ("radius_q25", f), ("radius_median", f),
        ("radius_mean", f), ("radius_q75", f), ("radius_q90", f), ("radius_max", f),
        ("radius_maxnorm_min", f), ("n_censored", i), ("n_not_star_shaped", i),
        ("n_no_gait", i), ("bounded_by", s), ("conv_tol", f), ("n_steps", i)])


def basin_summary_rows(slices: Sequence[str], rays: Sequence[str]) -> list[dict[str, Any]]:
    """One row per basin slice (``kind`` slice: outcome counts, converged fraction,
    steps to converge) and per ray set (``kind`` rays: radius statistics, censored
    and non-star-shaped counts, the converged fraction of the regular samples)."""
    from passivewalk.analyses.basin import slice_summary
    from passivewalk.dataset import canonical_json
    rows = []
    for path in slices:
        table = read_table(path)
        md = read_metadata(table)
        s = _finite_or_none(slice_summary(table.to_pandas()))
        b = md["basin"]
        a_, b_ = b["a"], b["b"]
        rows.append({
            "kind": "slice", "name": b["name"], "study": md["study"], "source": str(path),
            "config_hash": md["basin_hash"],
            "description": f"{a_['coord']} × {b_['coord']}: {a_['count']} × {b_['count']} "
                           f"cells, Δ{a_['coord']} in [{a_['start']:g}, {a_['stop']:g}], "
                           f"Δ{b_['coord']} in [{b_['start']:g}, {b_['stop']:g}]",
            "n": s["n_cells"], "n_converged": s["n_converged"], "n_walking": s["n_walking"],
            "n_fell": s["n_fell"], "n_invalid": s["n_invalid"],
            "converged_fraction": s["converged_fraction"],
            "converged_fraction_valid": s["converged_fraction_valid"],
            "steps_median": s["steps_median"], "steps_max": s["steps_max"],
            "fell_by_status": canonical_json(s["fell_by_status"]),
            "conv_tol": md["settings"].get("conv_tol"), "n_steps": md["settings"].get("n_steps"),
        })
    for path in rays:
        table = read_table(path)
        md = read_metadata(table)
        s, r = md["summary"], md["rays"]
        rows.append({
            "kind": "rays", "name": r["name"], "study": md["study"], "source": str(path),
            "config_hash": md["rays_hash"],
            "description": f"{r['k']} random rays (seed {r['seed']}, "
                           f"{RaySpec.from_dict(r).n_batches} batches), "
                           f"{r['n_samples']} samples up to r_max={r['r_max']:g}, "
                           f"{r['n_bisect']} bisections",
            "n": s["n_rays"], "converged_fraction": s.get("converged_fraction"),
            **{k: s.get(k) for k in ("radius_min", "radius_q10", "radius_q25", "radius_median",
                                     "radius_mean", "radius_q75", "radius_q90", "radius_max",
                                     "radius_maxnorm_min", "n_censored", "n_not_star_shaped",
                                     "n_no_gait")},
            "bounded_by": canonical_json(s.get("bounded_by", {})),
            "conv_tol": md["settings"].get("conv_tol"), "n_steps": md["settings"].get("n_steps"),
        })
    return rows


@_job
def run_basin_summary(slices: Sequence[str], rays: Sequence[str], output: str, *,
                      threads: int = 1) -> None:
    """Summary job: :func:`basin_summary_rows` of every slice and ray set, as Parquet."""
    import pyarrow as pa
    from passivewalk.dataset import FORMAT_VERSION, METADATA_KEY, canonical_json
    rows = basin_summary_rows(slices, rays)
    for r in rows:
        log.info("%s %s: converged fraction %s, median radius %s", r["kind"], r["name"],
                 r.get("converged_fraction"), r.get("radius_median"))
    md = {"format": "passivewalk-basins", "format_version": FORMAT_VERSION,
          "kind": "basin_summary", "sources": [r["source"] for r in rows],
          "package_version": __version__, "code_hash": code_fingerprint(), **git_info()}
    schema = _summary_schema().with_metadata({METADATA_KEY: canonical_json(md).encode()})
    write_table_atomic(pa.Table.from_pylist(rows, schema=schema), output)
    log.info("wrote %d rows to %s", len(rows), output)


# --- figures of a seed gait --------------------------------------------------------

@_job
def run_gait_figure(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, outputs, *,
                    threads: int = 1) -> None:
    """Figure job: the paper's Fig. 2 for a study's seed gait
    (:func:`passivewalk.analyses.trajectory.simulate_gait` + :func:`passivewalk.presentation.figures.plot_gait`)."""
    from passivewalk.presentation.figures import plot_gait
    from passivewalk.analyses.trajectory import simulate_gait
    study, rec, why = _seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    title = f"Fig. 2 for the gait of study {study.name}"
    if why:
        _save_message(outputs, title, why)
        return
    traj = simulate_gait(_params_of(rec), _state_of(rec), g.steps,
                         options=study.solver.options())
    log.info("simulated %d steps (%s), %d samples", traj.n_steps, ", ".join(traj.status),
             len(traj.t))
    title += f": {g.steps} steps, τ* = {rec['period']:.5f}"
    _save_figures(outputs, lambda stem, fmts: plot_gait(traj, stem, title=title, formats=fmts))


@_job
def run_eigenvalue_figure(spec: Mapping[str, Any], seed: str, outputs, *,
                          threads: int = 1) -> None:
    """Figure job: the eigenvalues of a study's seed gait in the complex plane with
    the unit circle (:func:`passivewalk.presentation.figures.plot_eigenvalues`); the published
    max|lambda| as a reference circle when the seed is an unchanged preset."""
    from passivewalk.presentation.figures import plot_eigenvalues
    study, rec, why = _seed_gait(spec, seed)
    title = f"Eigenvalues of the gait of study {study.name}"
    if why is None and rec.get("eig_re_0") is None:
        why = "the eigenvalues were not computed"
    if why:
        _save_message(outputs, title, why)
        return
    ev = np.array([complex(rec[f"eig_re_{k}"], rec[f"eig_im_{k}"]) for k in range(N_EIG)])
    ref = None if study.seed.changes else get_preset(study.seed.preset).max_abs_eigenvalue
    log.info("eigenvalues: %s", ", ".join(f"{z:.6f}" for z in ev))
    _save_figures(outputs, lambda stem, fmts: plot_eigenvalues(ev, stem, title=title,
                                                               reference=ref, formats=fmts))


#: Columns of a decay table (one row per perturbation and step).
DECAY_COLUMNS = ("label", "perturbation", "step", "dist_max", "dist_2", "status", "reason",
                 *[f"x_{n}" for n in STATE_NAMES])


def late_decay_rate(frame) -> float:
    """Mean contraction per step over the second half of a decay curve:
    (d_last / d_mid)^(1 / (n_last - n_mid)) of ``dist_max`` (NaN if too short)."""
    d = frame[np.isfinite(frame["dist_max"].astype(float)) & (frame["dist_max"] > 0)]
    if len(d) < 4:
        return float("nan")
    n, y = d["step"].to_numpy(), d["dist_max"].to_numpy(dtype=float)
    m = len(n) // 2
    return float((y[-1] / y[m]) ** (1.0 / (n[-1] - n[m])))


def solve_decay(gait: GaitFigures, study: Study, seed: Mapping[str, Any]):
    """Distance to q* step by step after each perturbation of ``gait``
    (:func:`passivewalk.analyses.basin.perturbation_decay`): a DataFrame with
    :data:`DECAY_COLUMNS`.  A perturbation that cannot be put on the section, or
    a missing seed gait, is one row with its status and reason."""
    import pandas as pd
    from passivewalk.analyses.basin import perturbation_decay
    from passivewalk.dataset import canonical_json
    rows = []
    for pert in gait.perturbations:
        base = {"label": GaitFigures.label(pert), "perturbation": canonical_json(dict(pert))}
        if seed["status"] != "ok":
            rows.append({**base, "step": 0, "status": "no_gait",
                         "reason": f"no seed gait: {seed['status']}: {seed['reason']}"})
            continue
        try:
            df = perturbation_decay(_state_of(seed), _params_of(seed), dict(pert),
                                    n_steps=gait.decay_steps, options=_physical(study))
        except ValueError as exc:
            rows.append({**base, "step": 0, "status": "invalid_state", "reason": str(exc)})
            continue
        for r in df.to_dict("records"):
            ok = r["status"] in ("start", "ok")
            rows.append({**base, **r, "reason": "" if ok else f"step {r['step']}: {r['status']}"})
        log.info("decay %s: %d steps, last distance %.3g, late rate %.4f per step",
                 base["label"], len(df) - 1, df["dist_max"].iloc[-1], late_decay_rate(df))
    frame = pd.DataFrame(rows, columns=list(DECAY_COLUMNS))
    frame["step"] = frame["step"].astype("int64")
    return frame


@_job
def run_decay(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, output: str, *,
              threads: int = 1) -> None:
    """Decay job: :func:`solve_decay` of a study's seed gait, as Parquet; the seed's
    max|lambda| and each curve's :func:`late_decay_rate` in the metadata."""
    from passivewalk.dataset import table_from_frame
    study, rec, _ = _seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    frame = solve_decay(g, study, rec)
    rates = {lab: late_decay_rate(df) for lab, df in frame.groupby("label", sort=False)}
    md = study_metadata(study, "decay")
    md.update(gait=g.to_dict(), max_abs_eigenvalue=rec.get("max_abs_eigenvalue"),
              late_rates=_finite_or_none(rates))
    write_table_atomic(table_from_frame(frame, md), output)
    log.info("wrote %d rows to %s", len(frame), output)


@_job
def run_decay_figure(decay: str, outputs, *, threads: int = 1) -> None:
    """Figure job: :func:`passivewalk.presentation.figures.plot_decay` of a decay table against
    C max|lambda|^n."""
    from passivewalk.presentation.figures import plot_decay
    md = read_metadata(decay)
    frame = read_table(decay).to_pandas()
    title = f"Decay of perturbations of the gait of study {md.get('study', '')}"
    rho = md.get("max_abs_eigenvalue")
    if rho is None:
        _save_message(outputs, title, str(frame["reason"].iloc[0]))
        return
    curves = {lab: df for lab, df in frame.groupby("label", sort=False)}
    _save_figures(outputs, lambda stem, fmts: plot_decay(curves, rho, stem, title=title,
                                                         formats=fmts))


@_job
def run_animation(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, output: str, *,
                  threads: int = 1) -> None:
    """Animation job: :func:`passivewalk.presentation.animation.animate_walker` of a study's seed
    gait (GIF), progress in the log."""
    from passivewalk.presentation.animation import animate_walker
    study, rec, why = _seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    title = f"{study.name}: the gait walking"
    if why:
        _save_message([output], title, why)
        return
    out = Path(output)
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    animate_walker(_params_of(rec), _state_of(rec), g.animation_steps, tmp, fps=g.fps,
                   options=study.solver.options(), progress=_progress)
    tmp.replace(out)
    log.info("wrote %s (%d bytes)", out, out.stat().st_size)


def compare_with_expected(actual_path: str, expected_csv: str, **kw) -> list[str]:
    """Differences between an aggregate file and a CSV of expected rows, per-column
    tolerances (:mod:`passivewalk.golden`)."""
    from passivewalk.golden import compare_with_expected as compare
    return compare(actual_path, expected_csv, **kw)
