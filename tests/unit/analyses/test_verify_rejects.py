"""Every check of the optimiser's verification and of its candidate evaluation can
reject: each constraint is shown failing just past the value the gait has, and
passing just inside it (the CI study's optimisation never sets ``max_friction``,
and its optimum passes every check).

The thresholds are placed around the values the verification itself measured on
the paper's gait (a first, accepting run), so a check comparing the wrong way, or
dropped, or comparing another quantity fails one of the two runs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from passivewalk.analyses.optimize.friction import friction_required
from passivewalk.analyses.optimize.objective import Evaluator, make_problem
from passivewalk.analyses.optimize.verify import verify_record

CHECKS = ("residual", "min_clearance", "min_normal_force", "static_margin",
          "friction_required")


@pytest.fixture(scope="module")
def paper():
    """The paper's gait as an optimiser record, and its verification with loose limits."""
    pr = make_problem(["W"], friction_metric=friction_required, max_friction=10.0,
                      min_clearance=-1.0, min_normal_force=-1.0, static_margin=-1.0,
                      residual_tol=1e-6)
    rec = Evaluator(pr).evaluate_batch([pr.start_unit])[0]
    assert rec["status"] == "ok", rec["reason"]
    out = verify_record(pr, rec)
    assert out["verified"] and set(out["constraint_ok"]) == set(CHECKS)
    return pr, rec, out["constraints"]


def _limits(c, side):
    """Problem fields just past (side=+1: rejecting) or just inside (-1) each measured value."""
    f = 1 + side * 1e-6
    return dict(residual_tol=c["residual"] / f, min_clearance=c["min_clearance"] * f,
                min_normal_force=c["min_normal_force"] * f, static_margin=c["static_margin"] * f,
                max_friction=c["friction_required"] / f)


def test_measured_constraints_are_the_gaits(paper):
    _, rec, c = paper
    assert 0 < c["residual"] < 1e-11
    # the fine trajectory's minima are the located ones of the record, to ~1e-8
    assert c["min_clearance"] == pytest.approx(rec["min_clearance"], abs=1e-8)
    assert c["min_normal_force"] == pytest.approx(rec["min_normal_force"], abs=1e-3)
    assert c["static_margin"] == pytest.approx(rec["Zcm"] - rec["R1"], abs=1e-15)
    assert c["friction_required"] == pytest.approx(rec["friction_required"], rel=1e-6)


def test_each_verification_check_rejects_just_past_its_limit(paper):
    pr, rec, c = paper
    out = verify_record(dataclasses.replace(pr, **_limits(c, +1)), rec)
    assert out["constraint_ok"] == {k: False for k in CHECKS}
    assert out["verified"] is False
    assert out["constraints"] == c          # the same gait, only the limits moved


def test_each_verification_check_accepts_just_inside_its_limit(paper):
    pr, rec, c = paper
    out = verify_record(dataclasses.replace(pr, **_limits(c, -1)), rec)
    assert out["constraint_ok"] == {k: True for k in CHECKS}
    assert out["verified"] is True


def test_friction_is_checked_only_with_a_metric_and_a_limit(paper):
    pr, rec, c = paper
    out = verify_record(dataclasses.replace(pr, max_friction=None), rec)
    assert "friction_required" not in out["constraint_ok"]
    assert out["constraints"]["friction_required"] == c["friction_required"]


def test_a_lost_gait_is_not_verified(paper):
    pr, rec, _ = paper
    bad = dict(rec, theta_sw=rec["theta_sw"] + 1.0, dtheta_st=-abs(rec["dtheta_st"]))
    out = verify_record(pr, bad)
    assert out["status"] != "ok" and out["verified"] is False


def test_candidate_friction_limit_rejects_and_accepts(paper):
    _, rec, _ = paper
    mu = rec["friction_required"]
    for limit, feasible in ((mu * (1 - 1e-6), False), (mu * (1 + 1e-6), True)):
        pr = make_problem(["W"], friction_metric=friction_required, max_friction=limit)
        r = Evaluator(pr).evaluate_batch([pr.start_unit])[0]
        assert r["friction_required"] == pytest.approx(mu, rel=1e-12)
        assert r["feasible"] is feasible, r["reason"]
        if not feasible:
            assert r["status"] == "infeasible" and "friction required" in r["reason"]
            assert r["fitness"] > r["score"]


@pytest.mark.parametrize("field,value,words", [
    ("min_normal_force", 1.2, "normal force"),
    ("min_clearance", 0.0029, "clearance"),
])
def test_candidate_gait_constraints_reject(field, value, words):
    pr = make_problem(["W"], **{field: value})
    r = Evaluator(pr).evaluate_batch([pr.start_unit])[0]
    assert r["status"] == "infeasible" and words in r["reason"] and not r["feasible"]
    assert np.isfinite(r["fitness"]) and r["fitness"] > r["score"]
