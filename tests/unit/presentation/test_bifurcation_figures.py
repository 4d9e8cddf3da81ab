"""Bifurcation diagram and eigenvalue path from a synthetic branch (PNG and SVG)."""

import xml.etree.ElementTree as ET

from passivewalk.presentation.bifurcation import plot_bifurcation, plot_eigenvalue_path
from passivewalk.solvers.branch import BranchProblem, BranchSettings, continue_branch

from toy_maps import DelayedLogistic, FoldMap


def _check(paths):
    assert [p.suffix for p in paths] == [".png", ".svg"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[0].stat().st_size > 5000
    assert ET.parse(paths[1]).getroot().tag.endswith("svg")


def test_figures(tmp_path):
    res = continue_branch(BranchProblem(FoldMap, 2, "mu", n_trivial=1), [0.5, 0.0], 0.25,
                          BranchSettings(max_points=40, bounds=(-1, 1.8)))
    assert any(p["branch_id"] == 1 for p in res.points)     # a period-2 branch is drawn
    _check(plot_bifurcation(res.points, res.events, tmp_path / "bif", title="fold map"))
    res = continue_branch(BranchProblem(DelayedLogistic, 2, "mu"), [0.4, 0.4], 1 / 0.6,
                          BranchSettings(max_points=40, bounds=(1.2, 2.5)))
    _check(plot_eigenvalue_path(res.points, res.events, tmp_path / "eig"))
    svg = (tmp_path / "eig.svg").read_text()
    assert "Neimark" in svg
