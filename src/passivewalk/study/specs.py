"""The plans of the probes around a study's seed gait: basin slices, ray sets, gait figures.

Each config section (``basins``, ``rays``, ``gaits``) becomes a frozen
dataclass that round-trips through ``to_dict``/``from_dict`` (the dict is what
a job receives); ``config_hash`` keys a probe's files to its settings.  Types,
keys, ranges and defaults are the schema's; only what it cannot say is
checked here (the study exists, the coordinates differ, stop >= start).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping, Sequence

from passivewalk.model.names import STATE_NAMES
from passivewalk.study._validate import (StudyConfigError, check_keys, check_name, integer,
                                         number, positive)
from passivewalk.study.dataset import FORMAT_VERSION, config_hash

__all__ = ["RESERVED_BASIN_NAMES", "SLICE_COORDS", "SliceAxis", "BasinSpec", "RaySpec",
           "DEFAULT_DECAY", "GaitFigures", "load_basins", "load_rays", "load_gaits"]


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
    check_name(where, name, "basin")
    if name in RESERVED_BASIN_NAMES:
        raise StudyConfigError(f"{where}: the name {name!r} is reserved "
                               f"(results/basins/{name}.parquet is the basins' summary)")
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping")
    check_keys(where, d, ("description", "study", "a", "b", "n_steps", "conv_tol"))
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
        check_keys(aw, ax, ("coord", "start", "stop", "count"))
        for k in ("coord", "start", "stop", "count"):
            if k not in ax:
                raise StudyConfigError(f"{aw}: missing key {k!r}")
        if ax["coord"] not in SLICE_COORDS:
            raise StudyConfigError(f"{aw}.coord: {ax['coord']!r} cannot be perturbed; choose "
                                   f"one of {', '.join(SLICE_COORDS)} (theta_sw is solved "
                                   "from the section constraint)")
        start, stop = number(f"{aw}.start", ax["start"]), number(f"{aw}.stop", ax["stop"])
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
        conv_tol = number(f"{where}.conv_tol", conv_tol)
        if conv_tol <= 0:
            raise StudyConfigError(f"{where}.conv_tol: must be > 0, got {conv_tol}")
    return BasinSpec(name, study, axes[0], axes[1], n_steps, conv_tol)


def load_basins(config: Mapping[str, Any], studies: Mapping[str, Any]) -> dict[str, BasinSpec]:
    """The config's ``basins`` section (slices of studies' seed gaits), checked."""
    basins = config.get("basins") or {}
    if not isinstance(basins, Mapping):
        raise StudyConfigError("basins: must be a mapping of names to slices")
    return {str(n): _parse_basin(n, d, studies) for n, d in basins.items()}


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


def _parse_rays(name: str, d: Mapping[str, Any], studies) -> RaySpec:
    where = f"rays.{name}"
    check_name(where, name, "ray-set")
    if not isinstance(d, Mapping):
        raise StudyConfigError(f"{where}: must be a mapping")
    check_keys(where, d, ("description", "study", "k", "batch_size", "seed", "r_max",
                           "n_samples", "n_bisect", "n_steps", "conv_tol"))
    if d.get("study") not in studies:
        raise StudyConfigError(f"{where}.study: {d.get('study')!r} is not a study; studies: "
                               f"{', '.join(studies)}")
    dflt = RaySpec(name, d["study"])
    k = integer(f"{where}.k", d.get("k", dflt.k), 1)
    batch_size = integer(f"{where}.batch_size", d.get("batch_size", min(k, dflt.batch_size)), 1)
    seed = integer(f"{where}.seed", d.get("seed", dflt.seed), 0)
    r_max = positive(f"{where}.r_max", d.get("r_max", dflt.r_max))
    n_samples = integer(f"{where}.n_samples", d.get("n_samples", dflt.n_samples), 1)
    n_bisect = integer(f"{where}.n_bisect", d.get("n_bisect", dflt.n_bisect), 0)
    n_steps = integer(f"{where}.n_steps", d.get("n_steps", dflt.n_steps), 1)
    conv_tol = d.get("conv_tol")
    if conv_tol is not None:
        conv_tol = positive(f"{where}.conv_tol", conv_tol)
    return RaySpec(name, d["study"], k, batch_size, seed, r_max, n_samples, n_bisect, n_steps,
                   conv_tol)


def load_rays(config: Mapping[str, Any], studies: Mapping[str, Any]) -> dict[str, RaySpec]:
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
    check_keys(where, d, ("steps", "decay", "animation"))
    dflt = GaitFigures(name)
    steps = integer(f"{where}.steps", d.get("steps", dflt.steps), 1)
    decay = d.get("decay") or {}
    if not isinstance(decay, Mapping):
        raise StudyConfigError(f"{where}.decay: must be a mapping with n_steps, perturbations")
    check_keys(f"{where}.decay", decay, ("n_steps", "perturbations"))
    decay_steps = integer(f"{where}.decay.n_steps", decay.get("n_steps", dflt.decay_steps), 1)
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
            out.append(tuple(sorted((c, number(f"{pw}.{c}", v)) for c, v in pert.items())))
        perturbations = tuple(out)
    anim = d.get("animation") or {}
    if not isinstance(anim, Mapping):
        raise StudyConfigError(f"{where}.animation: must be a mapping with steps, fps")
    check_keys(f"{where}.animation", anim, ("steps", "fps"))
    a_steps = integer(f"{where}.animation.steps", anim.get("steps", dflt.animation_steps), 1)
    fps = integer(f"{where}.animation.fps", anim.get("fps", dflt.fps), 1)
    return GaitFigures(name, steps, decay_steps, perturbations, a_steps, fps)


def load_gaits(config: Mapping[str, Any],
               studies: Mapping[str, Any]) -> dict[str, GaitFigures]:
    """The config's ``gaits`` section (figures of studies' seed gaits), checked."""
    gaits = config.get("gaits") or {}
    if not isinstance(gaits, Mapping):
        raise StudyConfigError("gaits: must be a mapping of study names to figure settings")
    return {str(n): _parse_gait(n, d, studies) for n, d in gaits.items()}

