"""Golden comparisons with per-column tolerances (passivewalk.study.golden).

Each tolerance must accept the committed expected rows against themselves and
against a fresh in-process computation, and must reject a change of the size
of a real bug in that column -- in particular for the columns the old single
tolerance 1e-9 * max(1, |a|, |b|) did not check (residual, the zero eigenvalue,
the ~3e-3 clearance).
"""

import numpy as np
import pandas as pd
import pytest

from conftest import EXPECTED
from passivewalk.study import dataset as D
from passivewalk.study import golden as G


@pytest.fixture(scope="module")
def paper():
    return D._frame(D.read_csv(EXPECTED / "paper.csv"))


def test_every_column_has_a_tolerance_or_is_exact(paper):
    for c in paper.columns:
        tol = G.tolerance_for(c)
        assert tol.rel >= 0 and tol.abs >= 0 and tol.zero >= 0
    assert G.tolerance_for("residual").zero == 1e-12
    assert G.tolerance_for("eig_abs_7").zero == 1e-9
    assert G.tolerance_for("phi").why.startswith("Newton")
    assert G.tolerance_for("x0_phi") is G.TOLERANCES["*"]


def test_committed_expected_rows_agree_with_themselves():
    for name, keys in (("paper", ("study", "col", "row")), ("tiny", ("study", "col", "row")),
                       ("basin_paper_tiny", ("i_a", "i_b")), ("rays_paper_rays_tiny", ("ray",))):
        t = D.read_csv(EXPECTED / f"{name}.csv")
        assert G.compare_golden(t, t, keys=keys) == [], name


# (column, changed value as a function of the expected one, should it be caught?)
CHANGES = [
    ("residual", lambda v: 5e-13, False),          # still converged: noise
    ("residual", lambda v: 2e-12, True),           # not converged to the Newton tolerance
    ("eig_abs_7", lambda v: 3e-16, False),         # the structural zero, other rounding
    ("eig_abs_7", lambda v: 1e-7, True),           # zero eigenvalue lost (e.g. no saltation)
    ("eig_abs_6", lambda v: v * (1 + 1e-10), False),
    ("eig_abs_6", lambda v: v * (1 + 1e-6), True),
    ("min_clearance", lambda v: v * (1 + 1e-10), False),
    ("min_clearance", lambda v: v + 5e-10, True),  # old 1e-9 absolute let this pass
    ("phi", lambda v: v + 1e-11, False),
    ("phi", lambda v: v + 5e-10, True),            # old tolerance: passed
    ("period", lambda v: v + 5e-10, False),
    ("period", lambda v: v + 5e-9, True),
    ("max_abs_eigenvalue", lambda v: v + 5e-9, True),
    ("min_normal_force", lambda v: v * (1 + 1e-7), True),
    ("alpha", lambda v: v + 1e-12, True),
]


@pytest.mark.parametrize("col, change, caught", CHANGES)
def test_tolerance_catches_changes_of_a_bugs_size(paper, col, change, caught):
    other = paper.copy()
    other[col] = other[col].map(change)
    problems = G.compare_golden(other, paper)
    assert bool(problems) == caught, (col, problems)
    if caught:
        assert col in problems[0] and "rel" in problems[0]


def test_nan_and_missing():
    tol = G.Tolerance(rel=1e-9)
    a = np.array([np.nan, 1.0, np.nan, np.inf])
    b = np.array([np.nan, np.nan, 1.0, np.inf])
    assert tol.agree(a, b).tolist() == [True, False, False, True]


def test_fresh_computation_agrees_with_expected(tiny_grid):
    """The CI study 'tiny' computed in-process now agrees, column by column, with the
    committed expected rows (so the tolerances are not tighter than reproducibility)."""
    _, _, agg = tiny_grid
    assert G.compare_with_expected(str(agg), str(EXPECTED / "tiny.csv")) == []
