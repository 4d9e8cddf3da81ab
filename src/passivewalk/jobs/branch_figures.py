"""Figure jobs of branches: the bifurcation diagram and the leading eigenvalues' path.

Reads a branch's points and events (:mod:`passivewalk.jobs.branch`), rebuilds the
records :mod:`passivewalk.presentation.bifurcation` draws, and saves each figure in
every format atomically; a branch without points gives a figure that says why.
"""

from __future__ import annotations

import math
from pathlib import Path

from passivewalk.jobs._common import job
from passivewalk.jobs._figio import save_figures, save_message
from passivewalk.presentation.bifurcation import plot_bifurcation, plot_eigenvalue_path
from passivewalk.study.dataset import read_metadata, read_table

__all__ = ["branch_records", "run_branch_figure"]


def branch_records(points_path: str, events_path: str) -> tuple[list[dict], list[dict]]:
    """Points (with ``eigenvalues`` as [[re, im], ...], NaN columns dropped) and events
    (with ``eigenvalue`` [re, im]) of a branch's two Parquet files."""
    pts = read_table(points_path).to_pandas().to_dict("records")
    for p in pts:
        evs, i = [], 0
        while f"ev{i}_re" in p:
            re, im = p[f"ev{i}_re"], p[f"ev{i}_im"]
            if re is not None and not math.isnan(re):
                evs.append([re, im])
            i += 1
        p["eigenvalues"] = evs
    evs = read_table(events_path).to_pandas().to_dict("records")
    for e in evs:
        e["eigenvalue"] = [e.get("eigenvalue_re"), e.get("eigenvalue_im")]
    return pts, evs


@job
def run_branch_figure(points: str, events: str, outputs, *, threads: int = 1) -> None:
    """Figure job: :func:`plot_bifurcation` and :func:`plot_eigenvalue_path` of one branch
    (``outputs``: the files of both; those with ``_bifurcation`` in their name get the
    diagram, ``_eigenpath`` the eigenvalues' path)."""
    md = read_metadata(points)
    spec = md.get("spec", {})
    pts, evs = branch_records(points, events)
    name, param = spec.get("name", ""), spec.get("param", "")
    for kind, plot, what in (("bifurcation", plot_bifurcation, "Bifurcation diagram"),
                             ("eigenpath", plot_eigenvalue_path, "Leading eigenvalues")):
        outs = [o for o in outputs if Path(o).stem.endswith("_" + kind)]
        title = f"{what} of branch {name} (along {param})"
        if not pts:
            why = "; ".join(str(e.get("reason")) for e in evs) or "no points"
            save_message(outs, title, why)
            continue
        save_figures(outs, lambda stem, fmts: plot(pts, evs, stem, title=title, formats=fmts))
