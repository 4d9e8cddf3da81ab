"""Jobs that simulate the seed gait to draw it: the paper's Fig. 2 and the animation.

:func:`passivewalk.analyses.trajectory.simulate_gait` from the seed record, then
:func:`passivewalk.presentation.figures.plot_gait` or
:func:`passivewalk.presentation.animation.animate_walker` (GIF, atomically).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from passivewalk.infra.files import atomic_write
from passivewalk.analyses.trajectory import simulate_gait
from passivewalk.jobs._common import job, log, seed_gait
from passivewalk.jobs._figio import save_figures, save_message
from passivewalk.presentation.animation import animate_walker
from passivewalk.presentation.figures import plot_gait
from passivewalk.study.rows import params_of, state_of
from passivewalk.study.specs import GaitFigures

__all__ = ["run_gait_figure", "run_animation"]


@job
def run_gait_figure(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, outputs, *,
                    threads: int = 1) -> None:
    """Figure job: the paper's Fig. 2 for a study's seed gait
    (:func:`passivewalk.analyses.trajectory.simulate_gait` + :func:`passivewalk.presentation.figures.plot_gait`)."""
    study, rec, why = seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    title = f"Fig. 2 for the gait of study {study.name}"
    if why:
        save_message(outputs, title, why)
        return
    traj = simulate_gait(params_of(rec), state_of(rec), g.steps,
                         options=study.solver.options())
    log.info("simulated %d steps (%s), %d samples", traj.n_steps, ", ".join(traj.status),
             len(traj.t))
    title += f": {g.steps} steps, τ* = {rec['period']:.5f}"
    save_figures(outputs, lambda stem, fmts: plot_gait(traj, stem, title=title, formats=fmts))


@job
def run_animation(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, output: str, *,
                  threads: int = 1) -> None:
    """Animation job: :func:`passivewalk.presentation.animation.animate_walker` of a study's seed
    gait (GIF), progress in the log."""
    study, rec, why = seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    title = f"{study.name}: the gait walking"
    if why:
        save_message([output], title, why)
        return
    with atomic_write(output, keep_suffix=True) as tmp:
        animate_walker(params_of(rec), state_of(rec), g.animation_steps, tmp, fps=g.fps,
                       options=study.solver.options(), progress=lambda msg: log.info("%s", msg))
    log.info("wrote %s (%d bytes)", output, Path(output).stat().st_size)
