"""Two-parameter boundary curves on a synthetic map with known curves:
x' = x + mu - q^2 - x^2 + 0.3 y, y' = 0 has its fold at mu = q^2 and its period
doubling at mu = 1 + q^2; the delayed logistic map with rate mu + q has its
Neimark-Sacker point at mu = 2 - q."""

import numpy as np
import pytest

from passivewalk.solvers.boundary import follow_boundary
from passivewalk.solvers.branch import BranchProblem, BranchSettings, continue_branch

from toy_maps import DelayedLogistic, FoldMap


class ShiftedFold(FoldMap):
    def __init__(self, mu, q):
        super().__init__(mu - q * q)


def _problem(q):
    return BranchProblem(lambda mu: ShiftedFold(mu, q), 2, "mu", n_trivial=1)


@pytest.fixture(scope="module")
def branch0():
    return continue_branch(_problem(0.0), [0.5, 0.0], 0.25,
                           BranchSettings(max_points=60, bounds=(-1, 1.5),
                                          follow_period_doubling=False))


@pytest.mark.parametrize("kind,offset", [("fold", 0.0), ("period_doubling", 1.0)])
def test_fold_and_pd_curves(branch0, kind, offset):
    ev = [e for e in branch0.events if e["type"] == kind][0]
    qs = np.linspace(0.0, 0.5, 11)
    cur = follow_boundary(_problem, kind, ev, qs, q_name="q")
    assert cur.status == "ok", cur.reason
    assert len(cur.points) == len(qs)
    for p in cur.points:
        assert p["type"] == kind
        assert abs(p["value"] - (offset + p["q"] ** 2)) < 1e-10


def test_neimark_sacker_curve():
    def problem(q):
        return BranchProblem(lambda mu: DelayedLogistic(mu + q), 2, "mu")

    res = continue_branch(problem(0.0), [0.4, 0.4], 1 / 0.6,
                          BranchSettings(max_points=40, bounds=(1.2, 2.5)))
    ev = [e for e in res.events if e["type"] == "neimark_sacker"][0]
    cur = follow_boundary(problem, "neimark_sacker", ev, np.linspace(0, 0.3, 7))
    assert cur.status == "ok", cur.reason
    for p in cur.points:
        assert abs(p["value"] - (2.0 - p["q"])) < 1e-10
        assert p["angle"] == pytest.approx(np.pi / 3, abs=1e-9)


def test_curve_lost_when_the_event_disappears():
    # A period doubling that exists only for q < 0.25 (the map is cut off beyond).
    class Cut(FoldMap):
        def __init__(self, mu, q):
            super().__init__(mu, fail_above=1.0 - 10 * (q - 0.25) if q > 0.25 else np.inf)

    def problem(q):
        return BranchProblem(lambda mu: Cut(mu, q), 2, "mu", n_trivial=1)

    res = continue_branch(problem(0.0), [0.5, 0.0], 0.25,
                          BranchSettings(max_points=60, bounds=(-1, 1.5),
                                         follow_period_doubling=False))
    ev = [e for e in res.events if e["type"] == "period_doubling"][0]
    cur = follow_boundary(problem, "period_doubling", ev, np.linspace(0, 0.5, 11))
    assert cur.status == "lost" and "q=0.3" in cur.reason
    assert all(p["q"] <= 0.25 + 1e-12 for p in cur.points)
