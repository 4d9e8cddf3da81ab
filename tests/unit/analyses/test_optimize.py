"""Gait optimisation: the inertia parameterisation, records of infeasible
candidates, a small optimisation (feasible, not worse than the start), determinism."""

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from passivewalk.model.parameters import (PARAM_NAMES, ParameterError, ParameterWarning,
                                          Parameters, TRIANGLE_TOLERANCE, get_preset)
from passivewalk.analyses.optimize.space import (INERTIA_NAMES, K_MIN, SearchSpace,
                                                 inertia_from_moments, moments_from_inertia,
                                                 parse_bound, parse_free)
from passivewalk.analyses.optimize.objective import (CONSTRAINT_COLUMNS, Evaluator,
                                                     lower_bound, make_problem,
                                                     nontrivial_moduli)
from passivewalk.analyses.optimize.search import best_feasible, run_start
from passivewalk.analyses.optimize.run import optimize

PAPER = get_preset("coleman2001").params
ALL12 = [n for n in PARAM_NAMES if n != "R2"]


def _inertia_space():
    return SearchSpace(free=tuple(INERTIA_NAMES), base=PAPER)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6))
def test_every_box_point_is_a_valid_tensor(u):
    sp = _inertia_space()
    assert sp.variables == ("k1", "k2", "k3", "r1", "r2", "r3")
    arr = sp.param_array(np.array(u))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ParameterWarning)   # not even a rounding warning
        p = Parameters.from_array(arr)
    eig = np.linalg.eigvalsh(p.inertia_tensor())
    assert eig[0] >= 2 * K_MIN ** 2 * (1 - 1e-9)
    assert eig[2] - eig[0] - eig[1] <= 1e-12


def test_inertia_round_trip():
    # a valid tensor: exact round trip
    t = inertia_from_moments([0.02, 0.05, 0.11], [0.3, -0.7, 1.1])
    s, r, clipped = moments_from_inertia(t)
    assert clipped == 0.0
    np.testing.assert_allclose(inertia_from_moments(s, r), t, atol=1e-14)
    # the paper's tensor breaks the triangle inequality by 1.6e-5: one second moment
    # is clipped, and the tensor comes back within that rounding
    s, r, clipped = moments_from_inertia(PAPER.inertia_tensor())
    assert 0 < clipped < TRIANGLE_TOLERANCE
    back = inertia_from_moments(s, r)
    assert np.max(np.abs(back - PAPER.inertia_tensor())) < 2e-5
    # through the search space (unit cube and back), all 12 free
    sp = SearchSpace(free=tuple(ALL12), base=PAPER)
    u, _ = sp.unit_of(PAPER)
    np.testing.assert_allclose(sp.param_array(u), PAPER.as_array(), atol=2e-5)


def test_parsing_and_bad_input():
    assert parse_free("alpha, W") == ("alpha", "W")
    assert parse_free("inertia")[:2] == ("Ixx", "Iyy")
    assert parse_bound("alpha=0.01:0.2") == ("alpha", (0.01, 0.2))
    for bad in ("alpha,Foo", "R2", ""):
        with pytest.raises(ParameterError):
            parse_free(bad)
    for bad in ("alpha=0.2", "alpha=0.3:0.1", "Foo=0:1", "alpha=a:b"):
        with pytest.raises(ParameterError):
            parse_bound(bad)
    sp = SearchSpace(free=("alpha",), base=PAPER, bounds={"alpha": (0.08, 0.1)})
    with pytest.raises(ParameterError, match="outside its box"):
        sp.check_start()


def test_lower_bound_is_geometric_mean():
    ev = np.array([0.8 + 0.1j, 0.8 - 0.1j, 0.5, -0.2, 1e-16, 0.3j, -0.3j, 0.1])
    m = nontrivial_moduli(ev)
    assert len(m) == 7 and m[0] == pytest.approx(abs(0.8 + 0.1j))
    assert lower_bound(ev) == pytest.approx(np.prod(m) ** (1 / 7))
    assert lower_bound(ev) <= m[0]


def test_infeasible_candidates_are_rows():
    pr = make_problem(["R1", "Zcm", "Xcm"], {"R1": (0.0, 0.6), "Zcm": (0.0, 1.0)})
    ev = Evaluator(pr)
    u0 = pr.start_unit
    start = ev.evaluate_batch([u0])[0]
    assert start["status"] == "ok" and start["feasible"] and start["evaluation"] == 0
    assert start["max_abs_eigenvalue"] == pytest.approx(0.8391559, abs=1e-5)
    # R1 above Zcm: the walker could stand -> rejected before any gait is solved
    u_stand = pr.space.to_unit([0.5, 0.3137, 0.0])
    # far from the start in Xcm: the gait is lost on the way (or found infeasible)
    u_far = pr.space.to_unit([0.1236, 0.3137, 0.45])
    recs = ev.evaluate_batch([u_stand, u_far])
    assert [r["evaluation"] for r in recs] == [1, 2]
    assert recs[0]["status"] == "infeasible" and "could stand" in recs[0]["reason"]
    assert recs[0]["static_margin"] < 0 and not recs[0]["feasible"]
    assert recs[1]["status"] != "ok" and recs[1]["reason"]
    for r in recs:
        assert math.isfinite(r["fitness"]) and r["fitness"] > start["fitness"]
        for c in CONSTRAINT_COLUMNS:
            assert c in r
        assert set(PARAM_NAMES) <= set(r)
    # a clearance constraint the start cannot meet: its row says so
    pr2 = make_problem(["W"], min_clearance=0.01)
    r2 = Evaluator(pr2).evaluate_batch([pr2.start_unit])[0]
    assert r2["status"] == "infeasible" and "clearance" in r2["reason"]
    assert r2["on_branch"] and r2["fitness"] > r2["max_abs_eigenvalue"]


def test_static_instability_counts_the_tube_radius():
    """With R2 > 0 the walker can stand when Zcm < R1 + R2 (model.statics): a candidate
    with R1 < Zcm < R1 + R2 is rejected before any gait is solved, with the margin
    Zcm - (R1 + R2) in its record; one with Zcm > R1 + R2 passes the check."""
    pr = make_problem(["R1", "Zcm"], {"R1": (0.0, 0.6), "Zcm": (0.0, 1.0)}, fixed={"R2": 0.1})
    ev = Evaluator(pr)
    u_stand = pr.space.to_unit([0.1236, 0.2])          # Zcm - R1 = 0.076 > 0, but < R2
    rec, fp = ev.evaluate_one(u_stand)
    assert fp is None and rec["status"] == "infeasible" and "could stand" in rec["reason"]
    assert rec["static_margin"] == pytest.approx(0.2 - 0.2236, abs=1e-12)
    assert "Zcm - (R1 + R2)" in rec["reason"]
    u_ok = pr.space.to_unit([0.1236, 0.3137])
    rec = ev._record(u_ok, pr.space.param_array(u_ok))
    assert rec["static_margin"] == pytest.approx(0.3137 - 0.2236, abs=1e-12)
    assert rec["static_margin"] > pr.static_margin


def test_path_evaluations_pinned():
    """Candidates reached along warm-start paths of several substeps (tangent predictor,
    ``continue_gait``): objective, fitness and substeps as the optimiser's own path
    routine gave them before it was replaced by ``continue_gait`` (measured at commit
    dc54f6c with the same candidates and evaluation order; agreement to the last bit,
    reasons included)."""
    pr = make_problem(["alpha", "W", "Xcm"])
    ev = Evaluator(pr)
    recs = ev.evaluate_batch([pr.start_unit])
    for c in ([0.06, 0.38, 0.0], [0.04, 0.3624, 0.0], [0.0702, 0.30, 0.002],
              [0.05, 0.45, -0.05]):
        recs += ev.evaluate_batch([pr.space.to_unit(c)])
    got = [(r["status"], r["anchor"], r["path_substeps"], r["fitness"], r["max_abs_eigenvalue"])
           for r in recs]
    expected = [("ok", -1, 0, 0.8084513899389514, 0.8391558628411406),
                ("ok", 0, 5, 0.8351940288260483, 0.9012269347956177),
                ("ok", 1, 10, 0.868471667625337, 0.9367456982375217),
                ("infeasible", 0, 3, 8.261318797742991, 1.0866847356505278),
                ("no_gait", 1, 8, 5.146627565982405, float("nan"))]
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        assert g[:3] == e[:3]
        assert g[3] == pytest.approx(e[3], rel=1e-12)
        assert g[4] == pytest.approx(e[4], rel=1e-12, nan_ok=True)
    assert recs[3]["reason"] == "clearance 0.0007686 < 0.0028"
    assert recs[4]["reason"] == ("no gait at s=0.412 on the path from evaluation 1: Newton line "
                                 "search failed (residual 0.00896); last trial: residual 0.0549")


def test_small_optimisation_feasible_and_not_worse():
    pr = make_problem(["alpha", "W"])
    res = optimize(pr, starts=1, seed=3, budget_s=60, max_evals=120, n_jobs=1, progress=None)
    df = res.records
    start = df[(df.start_id == 0) & (df.evaluation == 0)].iloc[0]
    assert res.best is not None and res.best["feasible"]
    assert res.best["max_abs_eigenvalue"] <= start["max_abs_eigenvalue"] + 1e-12
    assert res.verification["verified"]
    assert res.verification["min_clearance"] >= pr.min_clearance
    assert abs(res.verification["exact_minus_fd"]) < 1e-6
    assert res.verification["lower_bound"] <= res.verification["max_abs_eigenvalue"]
    assert set(df.phase) <= {"search", "polish"} and len(df) <= 120
    assert df.groupby("start_id").evaluation.apply(lambda e: e.is_unique).all()


def test_deterministic_for_a_seed():
    pr = make_problem(["alpha", "W"])
    a = run_start(pr, 0, 7, max_evals=40)
    b = run_start(pr, 0, 7, max_evals=40, workers=2)
    c = run_start(pr, 0, 8, max_evals=40)
    cols = ["alpha", "W", "max_abs_eigenvalue", "status", "fitness"]
    fa, fb = pd.DataFrame(a.records)[cols], pd.DataFrame(b.records)[cols]
    pd.testing.assert_frame_equal(fa, fb)
    assert not np.array_equal(fa[["alpha", "W"]].to_numpy(),
                              pd.DataFrame(c.records)[["alpha", "W"]].to_numpy())
    assert best_feasible(a.records)["evaluation"] == best_feasible(b.records)["evaluation"]


def test_problem_from_config():
    from passivewalk.analyses.optimize.run import problem_from_config
    pr = problem_from_config({"free": ["alpha", "W"], "bounds": {"W": [0.3, 0.4]},
                              "min_clearance": 1e-3, "fixed": {"R2": 0.0}})
    assert pr.space.variables == ("alpha", "W") and pr.space.bounds["W"] == (0.3, 0.4)
    assert pr.min_clearance == 1e-3
    with pytest.raises(ParameterError, match="unknown key"):
        problem_from_config({"free": "alpha", "budget": 3})
    with pytest.raises(ParameterError, match="required"):
        problem_from_config({})
    with pytest.raises(ParameterError, match="outside"):
        problem_from_config({"free": "W", "bounds": {"W": [0.5, 0.6]}})
