"""The whole config -> one validated plan, parsed once.

:func:`load_plan` is what the workflow (``workflow/rules/common.smk``) and
the report read: every section parsed and cross-checked in one pass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from passivewalk.study._validate import StudyConfigError, check_keys
from passivewalk.study.config import Study, parse_study, reproduce_studies
from passivewalk.study.specs import (BasinSpec, GaitFigures, RaySpec, load_basins, load_gaits,
                                     load_rays)

__all__ = ["Plan", "load_plan", "load_studies", "CONFIG_SECTIONS"]

#: Top-level keys of a workflow config.
CONFIG_SECTIONS = ("studies", "solver", "reproduce", "figures", "basins", "rays", "gaits")


@dataclass(frozen=True)
class Plan:
    """Everything a config asks for: studies by name, the studies compared with the
    paper, the basin slices, ray sets and gait figures, and whether figures are drawn."""

    studies: Mapping[str, Study]
    reproduce: tuple[str, ...]
    basins: Mapping[str, BasinSpec]
    rays: Mapping[str, RaySpec]
    gaits: Mapping[str, GaitFigures]
    figures: bool = True

    @property
    def grid_studies(self) -> list[str]:
        return [n for n, s in self.studies.items() if s.has_grid]


def load_plan(config: Mapping[str, Any]) -> Plan:
    """Parse and check a workflow config (every section, once).

    Raises :class:`StudyConfigError` naming the problem: unknown preset or
    parameter, stop < start, count < 1, the same parameter on both axes, invalid
    seed parameters, unknown keys.  Grid points whose parameters are invalid are
    not an error: they become rows with status ``invalid_parameters``.
    """
    if not isinstance(config, Mapping):
        raise StudyConfigError("config: must be a mapping")
    check_keys("config", config, CONFIG_SECTIONS)
    studies = config.get("studies")
    if not isinstance(studies, Mapping) or not studies:
        raise StudyConfigError("studies: at least one study is required")
    solver = config.get("solver") or {}
    out = {str(name): parse_study(name, d, solver) for name, d in studies.items()}
    return Plan(out, tuple(reproduce_studies(config, out)), load_basins(config, out),
                load_rays(config, out), load_gaits(config, out),
                bool(config.get("figures", True)))


def load_studies(config: Mapping[str, Any]) -> dict[str, Study]:
    """The studies of a config (the whole config is checked: :func:`load_plan`)."""
    return dict(load_plan(config).studies)
