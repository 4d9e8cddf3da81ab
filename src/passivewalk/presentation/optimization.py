"""Figures and tables of a gait optimisation: the history and the optimum beside the paper.

``history_curves`` computes what ``history_figure`` draws (best feasible
max|lambda| so far against the evaluation index, one curve per start, the
polish as its own curve), so the plotted data can be checked.
"""

from __future__ import annotations

from typing import Iterable, Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from passivewalk.model.parameters import PARAM_NAMES, Parameters
from passivewalk.presentation.figures import DEFAULT_FORMATS, save_figure

__all__ = ["history_curves", "history_figure", "plot_history", "comparison_table",
           "format_comparison", "plot_optimum"]


def history_curves(records: pd.DataFrame) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """start_id -> (evaluation indices, best feasible max|lambda| up to each), both
    starting at the first feasible evaluation of that start (start_id -1: polish)."""
    out = {}
    for sid, g in records.groupby("start_id", sort=True):
        g = g.sort_values("evaluation")
        obj = np.where(g["feasible"].to_numpy(bool), g["max_abs_eigenvalue"].to_numpy(float),
                       np.inf)
        best = np.minimum.accumulate(obj)
        keep = np.isfinite(best)
        out[int(sid)] = (g["evaluation"].to_numpy()[keep], best[keep])
    return out


def history_figure(records: pd.DataFrame, *, title: str | None = None,
                   reference: float | None = None, lower_bound: float | None = None) -> Figure:
    """Best feasible max|lambda| against evaluations, per start (log x axis).

    reference : a horizontal line (e.g. the start's max|lambda|); lower_bound : a
    dashed line (e.g. the optimum's geometric-mean bound)."""
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    for sid, (x, y) in history_curves(records).items():
        if len(x) == 0:
            continue
        label = "polish" if sid < 0 else f"start {sid}"
        ax.step(np.maximum(x, 1), y, where="post", label=label, lw=1.4)
    if reference is not None:
        ax.axhline(reference, color="0.4", lw=0.9, ls=":", label=f"start {reference:.4f}")
    if lower_bound is not None:
        ax.axhline(lower_bound, color="0.4", lw=0.9, ls="--",
                   label=f"geometric-mean bound {lower_bound:.4f}")
    ax.set_xscale("log")
    ax.set_xlabel("evaluation (within the start)")
    ax.set_ylabel(r"best feasible max$|\lambda|$")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return fig


def plot_history(records: pd.DataFrame, stem, *, title: str | None = None,
                 reference: float | None = None, lower_bound: float | None = None,
                 formats: Iterable[str] = DEFAULT_FORMATS) -> list:
    """Write ``history_figure`` as stem.<fmt>; returns the paths."""
    return save_figure(history_figure(records, title=title, reference=reference,
                                      lower_bound=lower_bound), stem, formats)


def comparison_table(optimum: Mapping[str, float] | Parameters,
                     reference: Mapping[str, float] | Parameters,
                     free: Iterable[str] = ()) -> pd.DataFrame:
    """One row per parameter: paper (reference) value, optimum value, difference, free?"""
    o = optimum.as_dict() if isinstance(optimum, Parameters) else dict(optimum)
    r = reference.as_dict() if isinstance(reference, Parameters) else dict(reference)
    free = set(free)
    return pd.DataFrame({
        "parameter": list(PARAM_NAMES),
        "paper": [float(r[n]) for n in PARAM_NAMES],
        "optimum": [float(o[n]) for n in PARAM_NAMES],
        "difference": [float(o[n]) - float(r[n]) for n in PARAM_NAMES],
        "free": [n in free for n in PARAM_NAMES],
    })


def format_comparison(table: pd.DataFrame) -> str:
    """Plain-text version of ``comparison_table``."""
    lines = [f"{'parameter':9s}  {'paper':>10s}  {'optimum':>11s}  {'difference':>11s}  free"]
    for row in table.itertuples():
        lines.append(f"{row.parameter:9s}  {row.paper:10.4f}  {row.optimum:11.6f}  "
                     f"{row.difference:+11.6f}  {'yes' if row.free else 'no'}")
    return "\n".join(lines)


def plot_optimum(params: Parameters, state, eigenvalues, stem, *, steps: int = 2,
                 reference: float | None = None, title: str | None = None,
                 animation: str | None = None, formats: Iterable[str] = DEFAULT_FORMATS,
                 options=None, animation_steps: int | None = None,
                 fps: int | None = None) -> list:
    """The optimum's Fig. 2 (``stem``_gait), its eigenvalues with the unit circle
    (``stem``_eigenvalues; ``reference``: e.g. the start's max|lambda| as a dotted
    circle) and, with ``animation`` (a .gif path), its animation: ``animation_steps``
    steps at ``fps`` frames per second (None: the config schema's defaults for a
    gait's animation, ``gaits: <study>: animation:``).  Paths written."""
    from passivewalk.analyses.trajectory import simulate_gait
    from passivewalk.presentation.figures import plot_eigenvalues, plot_gait
    traj = simulate_gait(params, np.asarray(state, dtype=float), steps, options=options)
    written = plot_gait(traj, f"{stem}_gait", title=title, formats=formats)
    written += plot_eigenvalues(eigenvalues, f"{stem}_eigenvalues", title=title,
                                reference=reference, formats=formats)
    if animation:
        from passivewalk.presentation.animation import animate_walker
        from passivewalk.study.schema import default
        n = default("gait", "animation", "steps") if animation_steps is None else animation_steps
        f = default("gait", "animation", "fps") if fps is None else fps
        written.append(animate_walker(params, np.asarray(state, dtype=float), int(n), animation,
                                      int(f), options=options, title=title))
    return written
