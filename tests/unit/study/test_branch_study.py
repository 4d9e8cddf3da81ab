"""The branches/boundaries study kinds: config validation, the branch job's Parquet
round trip, failures as data, the boundary table, the curves on the stability map."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT, ci_config
from passivewalk.analyses.branches import run_branch
from passivewalk.jobs import branch as JB
from passivewalk.jobs.branch_figures import branch_records, run_branch_figure
from passivewalk.jobs.figures import boundary_curves
from passivewalk.solvers.boundary import BoundaryCurve
from passivewalk.study import paths as P
from passivewalk.study._validate import StudyConfigError
from passivewalk.study.branches import BoundarySpec, BranchSpec
from passivewalk.study.dataset import read_metadata, read_table
from passivewalk.study.plan import load_plan

TEST_CONFIG = ci_config()
DEFAULT_CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _cfg(edit):
    c = copy.deepcopy(TEST_CONFIG)
    edit(c)
    return c


@pytest.mark.parametrize("edit, message", [
    (lambda c: c["branches"]["W_tiny"].update(param="Wx"),
     "branches.W_tiny.param: unknown parameter 'Wx'"),
    (lambda c: c["branches"]["W_tiny"].update(max_pts=3),
     "branches.W_tiny: unknown key 'max_pts'"),
    (lambda c: c["branches"]["W_tiny"].update(max_points="3"), "branches.W_tiny.max_points"),
    (lambda c: c["branches"]["W_tiny"].update(preset="colman"), "unknown preset 'colman'"),
    (lambda c: c["branches"]["W_tiny"].update(bounds=[0.5, 0.2]),
     "branches.W_tiny.bounds: hi 0.2 <= lo 0.5"),
    (lambda c: c["branches"]["W_tiny"].update(set={"R1": -1.0}), "branches.W_tiny.set"),
    (lambda c: c["boundaries"]["tiny_ns"].update(kind="hopf"),
     "boundaries.tiny_ns.kind: unknown boundary kind 'hopf'"),
    (lambda c: c["boundaries"]["tiny_ns"].update(colour="red"),
     "boundaries.tiny_ns: unknown key 'colour'"),
    (lambda c: c["boundaries"]["tiny_ns"].update(param="R1"),
     "boundaries.tiny_ns.param: 'R1' is not an axis of study 'tiny'"),
    (lambda c: c["boundaries"]["tiny_ns"].update(study="paper"),
     "boundaries.tiny_ns.study: study 'paper' has no grid"),
    (lambda c: c["boundaries"]["tiny_ns"].update(study="tinyy"), "'tinyy' is not a study"),
    (lambda c: c["boundaries"]["tiny_ns"].update(direction=0), "boundaries.tiny_ns.direction"),
])
def test_bad_branch_and_boundary_configs_name_the_key(edit, message):
    with pytest.raises(StudyConfigError) as exc:
        load_plan(_cfg(edit))
    assert message in str(exc.value)


def test_plans_parse_and_round_trip():
    for cfg in (TEST_CONFIG, DEFAULT_CONFIG):
        plan = load_plan(cfg)
        assert plan.branches and plan.boundaries
        for b in plan.branches.values():
            assert BranchSpec.from_dict(b.to_dict()) == b
        for b in plan.boundaries.values():
            assert BoundarySpec.from_dict(b.to_dict()) == b
            assert b.q in [a.param for a in plan.studies[b.study].axes] != b.param
        outs = P.all_outputs(plan)
        assert all(P.BOUNDARY.format(study=b.study, boundary=n) in outs
                   for n, b in plan.boundaries.items())
    plan = load_plan(DEFAULT_CONFIG)
    assert sorted(b.param for b in plan.branches.values()) == ["R1", "W", "Zcm", "alpha"]
    assert {b.study for b in plan.boundaries.values()} == {"alpha_W", "alpha_R1"}
    assert {"neimark_sacker", "grazing"} <= {b.kind for b in plan.boundaries.values()}


def test_q_paths_start_at_the_seed_and_cover_the_box():
    b = load_plan(TEST_CONFIG).boundaries["tiny_ns"]
    up, down = b.q_paths(0.0702)
    assert up == [0.0702, 0.074]
    assert down[0] == 0.0702 and down[-1] == pytest.approx(0.015) and np.all(np.diff(down) < 0)
    assert len(up) + len(down) - 2 == b.count


SPEC = {"name": "w_short", "param": "W", "max_points": 3, "bounds": [0.34, 0.38]}


def test_branch_job_round_trip(tmp_path):
    spec = BranchSpec.from_dict({**SPEC, "preset": "coleman2001", "rtol": 1e-12,
                                 "atol": 1e-12})
    pts_out, evs_out = tmp_path / "points.parquet", tmp_path / "events.parquet"
    JB.run_branch_job(spec.to_dict(), str(pts_out), str(evs_out))
    md = read_metadata(pts_out)
    assert md["kind"] == "branch_points" and md["config_hash"] == spec.config_hash
    assert md["code_hash"] == JB.CODE and md["spec"] == spec.to_dict()
    assert read_metadata(evs_out)["kind"] == "branch_events"
    points, events = run_branch(spec.run_spec())
    pts, evs = branch_records(str(pts_out), str(evs_out))
    assert len(pts) == len(points) and len(evs) == len(events) > 0
    for a, b in zip(points, pts):
        assert a["param_value"] == b["param_value"] and a["stable"] == b["stable"]
        assert np.array_equal(np.array(a["eigenvalues"]), np.array(b["eigenvalues"]))
        assert [b[n] for n in ("phi", "psi", "theta_st", "theta_sw")] == a["state"][:4]
    assert [e["type"] for e in events] == [e["type"] for e in evs]
    assert {e["type"] for e in evs} <= {"end", "neimark_sacker", "grazing", "fold"}
    outs = [str(tmp_path / f"w_short_{k}.{f}") for k in ("bifurcation", "eigenpath")
            for f in ("png", "svg")]
    run_branch_figure(str(pts_out), str(evs_out), outs)
    assert all(Path(o).stat().st_size > 1000 for o in outs)


def test_a_failed_branch_is_a_lost_event(tmp_path, monkeypatch):
    def boom(spec):
        raise RuntimeError("the step map exploded")
    monkeypatch.setattr(JB, "run_branch", boom)
    pts_out, evs_out = tmp_path / "p.parquet", tmp_path / "e.parquet"
    JB.run_branch_job(BranchSpec.from_dict({**SPEC}).to_dict(), str(pts_out), str(evs_out))
    assert read_table(pts_out).num_rows == 0
    [e] = read_table(evs_out).to_pylist()
    assert e["type"] == "lost" and "the step map exploded" in e["reason"]
    assert e["value"] == pytest.approx(0.3624) and not e["located"]
    outs = [str(tmp_path / f"x_{k}.png") for k in ("bifurcation", "eigenpath")]
    run_branch_figure(str(pts_out), str(evs_out), outs)
    assert all(Path(o).is_file() for o in outs)


def _event(q, value):
    return {"type": "neimark_sacker", "param": "W", "value": value, "eigenvalue": [-0.9, 0.43],
            "angle": 2.7, "state": [0.1] * 8, "period": 1.0, "branch_id": 0,
            "steps_per_period": 1, "arclength": -0.1, "located": True, "reason": "r",
            "q": q, "q_name": "alpha"}


def test_boundary_frame_and_curves(tmp_path):
    b = load_plan(TEST_CONFIG).boundaries["tiny_ns"]
    up = BoundaryCurve("neimark_sacker", "alpha", [_event(0.07, 0.32), _event(0.074, 0.323)],
                       "ok", "2 points")
    down = BoundaryCurve("neimark_sacker", "alpha", [_event(0.07, 0.32), _event(0.05, 0.30)],
                         "lost", "not found at alpha=0.03")
    df = JB.boundary_frame(b, [("up", up), ("down", down)])
    ok = df[df["status"] == "ok"]
    assert sorted(ok["q"]) == [0.05, 0.07, 0.074]  # the shared seed point once
    [lost] = df[df["status"] == "lost"].to_dict("records")
    assert lost["half"] == "down" and lost["q"] == 0.05 and math.isnan(lost["value"])
    assert "not found" in lost["reason"]
    assert set(df["kind"]) == {"neimark_sacker"} and set(df["q_name"]) == {"alpha"}
    path = tmp_path / "c.parquet"
    JB.write_frame(df, {"kind": "boundary"}, str(path))
    [c] = boundary_curves([str(path)], "alpha", "W")
    assert list(c["x"]) == [0.05, 0.07, 0.074] and list(c["y"]) == [0.30, 0.32, 0.323]
    assert boundary_curves([str(path)], "alpha", "R1") == []
