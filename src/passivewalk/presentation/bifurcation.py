"""Figures of branches: the bifurcation diagram and the eigenvalues' path.

Both take the records of :func:`passivewalk.solvers.branch.continue_branch` (lists of
dicts, or DataFrames with the same columns): points with ``param_value``,
``max_abs_eigenvalue``, ``period``, ``stable``, ``branch_id``, ``steps_per_period``,
``eigenvalues`` ([[re, im], ...], nontrivial, largest modulus first); events with
``type``, ``value``, ``eigenvalue``, ``branch_id``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from passivewalk.presentation.figures import DEFAULT_FORMATS, PARAM_LABELS, save_figure

__all__ = ["plot_bifurcation", "plot_eigenvalue_path", "EVENT_STYLE"]

#: marker, colour and legend text of each event type.
EVENT_STYLE = {
    "fold": ("^", "k", "fold (λ = +1)"),
    "branch_point": ("P", "k", "branch point (λ = +1)"),
    "period_doubling": ("s", "C1", "period doubling (λ = −1)"),
    "neimark_sacker": ("o", "C3", "Neimark–Sacker (|λ| = 1, complex)"),
    "grazing": ("v", "C4", "grazing (mid-swing scuff appears)"),
    "liftoff": ("D", "C5", "liftoff (normal force 0)"),
    "static_stability": ("*", "C2", "static stability (Z_cm = R1 + R2)"),
    "lost": ("X", "0.3", "branch lost"),
}


def _records(data) -> list[dict]:
    if hasattr(data, "to_dict"):
        return data.to_dict("records")
    return list(data)


def _runs(flags):
    """Index ranges [i0, i1] of consecutive equal flags (each run shares its end point
    with the next, so the drawn line is continuous)."""
    out, i0 = [], 0
    for i in range(1, len(flags) + 1):
        if i == len(flags) or flags[i] != flags[i0]:
            out.append((i0, min(i, len(flags) - 1), flags[i0]))
            i0 = i
    return out


def plot_bifurcation(points, events, stem, *, title: str | None = None,
                     formats=DEFAULT_FORMATS, dpi: int = 150, figsize=(6.4, 6.0)) -> list[Path]:
    """max|λ| (log scale, the unit line marked) and the step period against the free
    parameter, per branch; stable parts solid, unstable parts dashed and pale;
    events marked by type.  For period-2 branches the period shown is the mean of
    the two steps (so it joins the period-1 branch at the doubling)."""
    pts = _records(points)
    evs = [e for e in _records(events) if e.get("type") in EVENT_STYLE]
    param = pts[0]["param_name"] if pts else (evs[0]["param"] if evs else "parameter")
    fig = Figure(figsize=figsize)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    branches = sorted({p["branch_id"] for p in pts})
    for b in branches:
        rows = [p for p in pts if p["branch_id"] == b]
        x = np.array([p["param_value"] for p in rows])
        lam = np.array([p["max_abs_eigenvalue"] for p in rows])
        per = np.array([p["period"] / p["steps_per_period"] for p in rows])
        col = f"C{b % 10}" if b else "C0"
        k = rows[0]["steps_per_period"]
        for i0, i1, st in _runs([bool(p["stable"]) for p in rows]):
            sl = slice(i0, i1 + 1)
            kw = dict(color=col, lw=2.0, ls="-") if st else dict(color=col, lw=1.0, ls="--",
                                                                 alpha=0.55)
            ax1.plot(x[sl], lam[sl], **kw)
            ax2.plot(x[sl], per[sl], **kw)
        ax1.plot([], [], color=col, lw=1.5, label=f"branch {b} (period {k})")
    ax1.axhline(1.0, color="k", lw=0.8, ls=":")
    ax1.set_yscale("log")
    ax1.set_ylabel("max |λ| (nontrivial)")
    ax2.set_ylabel("step period τ")
    ax2.set_xlabel(f"${PARAM_LABELS.get(param, param)}$")
    seen = set()
    for e in evs:
        m, c, text = EVENT_STYLE[e["type"]]
        match = [p for p in pts if p["branch_id"] == e["branch_id"]
                 and p["point_type"] == e["type"] and abs(p["param_value"] - e["value"]) < 1e-9]
        if not match:
            continue
        p = match[0]
        lab = text if e["type"] not in seen else None
        seen.add(e["type"])
        ax1.scatter([p["param_value"]], [p["max_abs_eigenvalue"]], marker=m, color=c, s=45,
                    zorder=4, label=lab, edgecolors="k", linewidths=0.5)
        ax2.scatter([p["param_value"]], [p["period"] / p["steps_per_period"]], marker=m,
                    color=c, s=45, zorder=4, edgecolors="k", linewidths=0.5)
    handles, labels = ax1.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", lw=2), Line2D([], [], color="0.3", lw=1, ls="--")]
    labels += ["stable", "unstable"]
    ax1.legend(handles, labels, fontsize=6.5, loc="best", frameon=False, ncol=2)
    if title:
        ax1.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem, formats, dpi)


def plot_eigenvalue_path(points, events, stem, *, branch_id: int = 0, n_leading: int = 4,
                         radius: float = 1.6, title: str | None = None,
                         formats=DEFAULT_FORMATS, dpi: int = 150, figsize=(5.4, 4.6)
                         ) -> list[Path]:
    """The ``n_leading`` largest nontrivial eigenvalues of every point of one branch in
    the complex plane, coloured by the parameter, with the unit circle; the critical
    eigenvalues of its events (and their conjugates) marked.  Eigenvalues beyond
    ``radius`` are left out (the axes would otherwise be dominated by them)."""
    pts = [p for p in _records(points) if p["branch_id"] == branch_id]
    evs = [e for e in _records(events) if e.get("branch_id") == branch_id
           and e.get("type") in ("neimark_sacker", "period_doubling", "fold", "branch_point")]
    param = pts[0]["param_name"] if pts else "parameter"
    fig = Figure(figsize=figsize)
    ax = fig.subplots()
    ax.add_patch(Circle((0, 0), 1.0, fill=False, color="k", lw=1.2))
    xs, ys, cs = [], [], []
    for p in pts:
        for re, im in list(p["eigenvalues"])[:n_leading]:
            if np.hypot(re, im) <= radius:
                xs.append(re)
                ys.append(im)
                cs.append(p["param_value"])
    sc = ax.scatter(xs, ys, c=cs, s=6, cmap="viridis", zorder=2)
    fig.colorbar(sc, ax=ax, label=f"${PARAM_LABELS.get(param, param)}$")
    seen = set()
    for e in evs:
        m, c, text = EVENT_STYLE[e["type"]]
        re, im = e["eigenvalue"]
        lab = text if e["type"] not in seen else None
        seen.add(e["type"])
        ax.scatter([re, re], [im, -im], marker=m, color=c, s=60, edgecolors="k", linewidths=0.6,
                   zorder=4, label=lab)
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.set_xlim(-radius, radius)
    ax.set_ylim(-radius, radius)
    ax.set_aspect("equal")
    ax.set_xlabel("Re λ")
    ax.set_ylabel("Im λ")
    if seen:
        ax.legend(fontsize=7, loc="lower left", frameon=False)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, stem, formats, dpi)
