"""The walker's boundary curves: a kind with no event on the branch is a lost curve
naming kind, second parameter and why; the changes and the direction asked for are
the ones used (mutation-testing survivors)."""

from __future__ import annotations

import pytest

from passivewalk.analyses.branches import walker_boundary


def test_no_such_event_is_a_lost_curve_that_says_why():
    cur = walker_boundary("fold", "W", "alpha", [0.0702, 0.071], direction=1, max_points=2)
    assert (cur.kind, cur.q_name, cur.status, cur.points) == ("fold", "alpha", "lost", [])
    assert cur.reason == "no fold event on the branch along W"


def test_changes_and_q_reach_the_curve():
    cur = walker_boundary("neimark_sacker", "W", "alpha", [0.0702, 0.0712], direction=-1,
                          changes={"Zcm": 0.3}, max_points=30)
    assert cur.status == "ok", cur.reason
    assert [p["q"] for p in cur.points] == [0.0702, 0.0712]
    assert all(p["q_name"] == "alpha" and p["params"]["Zcm"] == 0.3 for p in cur.points)
    assert [p["params"]["alpha"] for p in cur.points] == pytest.approx([0.0702, 0.0712],
                                                                       abs=1e-15)
    # below the seed's W (direction -1): the first NS point under W = 0.3624
    assert all(p["value"] < 0.3624 for p in cur.points)
