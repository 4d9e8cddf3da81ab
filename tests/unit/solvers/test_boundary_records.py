"""The records of a two-parameter boundary curve (mutation-testing survivors): the curve
names its kind and second parameter, every point carries q, the nearest event is
picked when a branch has several, and a curve that cannot start says why."""

from __future__ import annotations

import numpy as np

from passivewalk.solvers.boundary import _pick, follow_boundary
from passivewalk.solvers.branch import BranchProblem, BranchSettings, continue_branch
from toy_maps import FoldMap


class _Shifted(FoldMap):                 # fold at mu = q^2, period doubling at mu = 1 + q^2
    def __init__(self, mu, q):
        super().__init__(mu - q * q)


def _problem(q):
    return BranchProblem(lambda mu: _Shifted(mu, q), 2, "mu", n_trivial=1)


def _pd_event():
    res = continue_branch(_problem(0.0), [0.5, 0.0], 0.25,
                          BranchSettings(max_points=60, bounds=(-1, 1.5),
                                         follow_period_doubling=False))
    return [e for e in res.events if e["type"] == "period_doubling"][0]


def test_curve_records_name_kind_and_q():
    ev = _pd_event()
    cur = follow_boundary(_problem, "period_doubling", ev, [0.0, 0.1, 0.2], q_name="q")
    assert (cur.kind, cur.q_name, cur.status) == ("period_doubling", "q", "ok")
    assert cur.reason == "3 points"
    assert [p["q"] for p in cur.points] == [0.0, 0.1, 0.2]
    assert all(p["q_name"] == "q" and p["type"] == "period_doubling" for p in cur.points)
    # the first point is the event itself; no period-2 branch is followed on the way
    assert cur.points[0]["value"] == ev["value"]
    assert all(p["branch_id"] == 0 for p in cur.points)


def test_pick_takes_the_located_event_of_the_kind_nearest_the_previous_value():
    evs = [{"type": "fold", "located": True, "value": 0.9},
           {"type": "fold", "located": True, "value": -0.2},
           {"type": "fold", "located": False, "value": 0.0},
           {"type": "grazing", "located": True, "value": 0.01},
           {"type": "fold", "located": True, "value": 0.3}]
    assert _pick(evs, "fold", 0.0)["value"] == -0.2
    assert _pick(evs, "fold", 0.7)["value"] == 0.9
    assert _pick(evs, "fold", 0.2)["value"] == 0.3
    assert _pick(evs, "neimark_sacker", 0.0) is None


def test_curve_that_cannot_start_says_why():
    ev = _pd_event()

    def broken(q):
        return BranchProblem(lambda mu: FoldMap(mu, fail_above=-10.0), 2, "mu", n_trivial=1)

    cur = follow_boundary(broken, "period_doubling", ev, [0.0, 0.1], q_name="q")
    assert (cur.kind, cur.q_name, cur.status) == ("period_doubling", "q", "lost")
    assert cur.reason.startswith("no gait next to the boundary at q=0.1: ")
    assert "beyond the edge" in cur.reason
    assert len(cur.points) == 1 and cur.points[0]["q"] == 0.0


class _Fast(FoldMap):                    # period doubling at mu = 1 + 5 q^2
    def __init__(self, mu, q):
        super().__init__(mu - 5 * q * q)


def _fast(q):
    return BranchProblem(lambda mu: _Fast(mu, q), 2, "mu", n_trivial=1)


def test_curve_lost_when_the_event_jumps_or_is_not_found():
    ev = _pd_event()
    cur = follow_boundary(_fast, "period_doubling", ev, [0.0, 0.05], q_name="q", max_jump=0.01)
    assert (cur.kind, cur.q_name, cur.status, len(cur.points)) == ("period_doubling", "q", "lost", 1)
    assert cur.reason.startswith("period_doubling found 0.0125 away (limit 0.01) near mu=1 at "
                                 "q=0.05: the curve may turn back in q"), cur.reason
    # within the default limit (0.05 while nothing has moved yet) the same step is taken
    ok = follow_boundary(_fast, "period_doubling", ev, [0.0, 0.05], q_name="q")
    assert ok.status == "ok" and abs(ok.points[1]["value"] - 1.0125) < 1e-10
    far = follow_boundary(_fast, "period_doubling", ev, [0.0, 0.3], q_name="q", search_points=1)
    assert far.status == "lost" and len(far.points) == 1
    assert far.reason.startswith("period_doubling not found near mu=1 at q=0.3"), far.reason
