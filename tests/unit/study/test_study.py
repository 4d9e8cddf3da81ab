"""Study logic in-process: config checks, seed/spine/column fan-out, failures as rows."""

import copy
import math

import numpy as np
import pytest

from passivewalk import solve_gait
from passivewalk.study import config as SC
from passivewalk.study import fanout as SF
from passivewalk.study import plan as SP
from passivewalk.study import probes as SPR
from passivewalk.study import rows as SR
from passivewalk.study import specs as SS
from passivewalk.study.dataset import DETERMINISTIC_EXCLUDE, STATE_NAMES

BASE = {
    # Physical branches: a mid-swing scuff ends a branch (the W = 0.24 row below).
    "solver": {"allow_scuff": False},
    "studies": {
        "paper": {"seed": {"preset": "coleman2001"}},
        "tiny": {
            "seed": {"preset": "coleman2001"},
            "grid": [{"param": "alpha", "start": 0.066, "stop": 0.074, "count": 3},
                     {"param": "W", "start": 0.24, "stop": 0.42, "count": 3}],
        },
    },
    "reproduce": ["paper"],
    "basins": {
        "b": {"study": "paper", "a": {"coord": "psi", "start": -0.005, "stop": 0.005, "count": 3},
              "b": {"coord": "dpsi", "start": -0.02, "stop": 0.02, "count": 3}, "n_steps": 40},
    },
}


def _cfg(**edits):
    cfg = copy.deepcopy(BASE)
    for path, value in edits.items():
        d = cfg
        keys = path.split("__")
        for k in keys[:-1]:
            d = d[int(k)] if k.isdigit() else d[k]
        d[keys[-1]] = value
    return cfg


@pytest.fixture(scope="module")
def studies():
    return SP.load_studies(BASE)


@pytest.fixture(scope="module")
def tiny(studies):
    return studies["tiny"]


@pytest.fixture(scope="module")
def seed_rec(tiny):
    return SF.solve_seed(tiny)


@pytest.fixture(scope="module")
def spine(tiny, seed_rec):
    return SF.solve_spine(tiny, seed_rec, threads=2)


def _strip(recs):
    return [{k: v for k, v in r.items() if k not in DETERMINISTIC_EXCLUDE} for r in recs]


def _same(a, b):
    return all((x == y) or (isinstance(x, float) and isinstance(y, float) and math.isnan(x)
                            and math.isnan(y)) for x, y in zip(a.values(), b.values())) \
        and a.keys() == b.keys()


# --- configuration -----------------------------------------------------------------

def test_config_roundtrip(studies, tiny):
    assert set(studies) == {"paper", "tiny"}
    assert not studies["paper"].has_grid and studies["paper"].n_cols == 1
    assert tiny.n_cols == 3 and tiny.n_rows == 3
    assert tiny.axes[1].values() == pytest.approx((0.24, 0.33, 0.42), abs=1e-15)
    assert SC.Study.from_dict(tiny.to_dict()) == tiny
    assert SC.reproduce_studies(BASE, studies) == ["paper"]
    # The free-text description changes neither the hash nor the job spec.
    described = SP.load_studies(_cfg(studies__tiny__description="words"))["tiny"]
    assert described.config_hash == tiny.config_hash
    assert described.to_dict() == tiny.to_dict()
    finer = SP.load_studies(_cfg(studies__tiny__grid__1__count=4))["tiny"]
    assert finer.config_hash != tiny.config_hash
    tighter = SP.load_studies({**BASE, "solver": {"newton_tol": 1e-11}})["tiny"]
    assert tighter.solver.newton_tol == 1e-11 and tighter.config_hash != tiny.config_hash
    own = SP.load_studies(_cfg(studies__tiny__solver={"rtol": 1e-11}))
    assert own["tiny"].solver.rtol == 1e-11 and own["paper"].solver.rtol == 1e-12


@pytest.mark.parametrize("edits, message", [
    ({"studies__tiny__seed__preset": "colman2001"}, "unknown preset 'colman2001'"),
    ({"studies__tiny__grid__0__param": "beta"}, "unknown parameter 'beta'"),
    ({"studies__tiny__seed__set": {"gamma": 1.0}}, "unknown parameter 'gamma'"),
    ({"studies__tiny__grid__1__stop": 0.1}, "grid[1] (W): stop 0.1 < start 0.24"),
    ({"studies__tiny__grid__0__count": 0}, "grid[0].count: must be >= 1"),
    ({"studies__tiny__grid__0__count": 2.5}, "grid[0].count: must be an integer"),
    ({"studies__tiny__grid__1__param": "alpha"}, "both axes vary 'alpha'"),
    ({"studies__tiny__grdi": []}, "unknown key 'grdi'"),
    ({"studies__tiny__seed__set": {"W": -1.0}}, "parameter W"),
    ({"studies__tiny__grid__0__start": "0.1"}, "grid[0].start: must be a number"),
    ({"studies__tiny__solver": {"rtol": -1.0}}, "rtol"),
    ({"reproduce": ["tiny"]}, "must have no grid"),
    ({"reproduce": ["nope"]}, "'nope' is not a study"),
    ({"basins__b__study": "nope"}, "basins.b.study: 'nope' is not a study"),
    ({"basins__b__a__coord": "theta_sw"}, "'theta_sw' cannot be perturbed"),
    ({"basins__b__b__coord": "psi"}, "a and b both perturb 'psi'"),
    ({"basins__b__a__stop": -0.01}, "basins.b.a (psi): stop -0.01 < start -0.005"),
    ({"basins__b__n_steps": 0}, "basins.b.n_steps: must be an integer >= 1"),
    ({"studies__tiny__column_jobs": 0}, "column_jobs: must be >= 1"),
    ({"studies__tiny__column_jobs": 1.5}, "column_jobs: must be an integer"),
])
def test_bad_config_names_the_problem(edits, message):
    with pytest.raises(SC.StudyConfigError) as err:
        SP.load_studies(_cfg(**edits))
    assert message in str(err.value)
    assert any(w in str(err.value) for w in ("tiny", "reproduce", "basins.b"))


def test_split_goes_outwards():
    assert SF.split_branches([0.1, 0.2, 0.3, 0.4], 0.25) == ([2, 3], [1, 0])
    assert SF.split_branches([0.1, 0.2, 0.3], 0.2) == ([1, 2], [0])
    assert SF.split_branches([0.1, 0.2], 0.5) == ([], [1, 0])


# --- computation -------------------------------------------------------------------

def test_seed_is_the_preset_gait(studies):
    rec = SF.solve_seed(studies["paper"])
    assert rec["status"] == "ok" and rec["stable"]
    assert rec["col"] is None and rec["row"] is None
    ref = solve_gait("coleman2001").fixed_point
    assert rec["max_abs_eigenvalue"] == pytest.approx(ref.max_abs_eigenvalue, abs=1e-12)
    rows = SR.reproduction_rows(studies["paper"], rec)
    assert [r["quantity"] for r in rows][-2:] == ["period", "max_abs_eigenvalue"]
    assert all(r["ok"] for r in rows), rows


def test_changed_seed_matches_solve_gait():
    st = SP.load_studies(_cfg(studies__tiny__seed__set={"alpha": 0.072}))["tiny"]
    rec = SF.solve_seed(st)
    ref = solve_gait("coleman2001", {"alpha": 0.072}).fixed_point
    assert rec["status"] == "ok" and rec["alpha"] == 0.072
    assert rec["continuation_steps"] >= 1
    np.testing.assert_allclose([rec[n] for n in STATE_NAMES], ref.state, atol=1e-9)
    assert rec["max_abs_eigenvalue"] == pytest.approx(ref.max_abs_eigenvalue, abs=1e-9)


@pytest.mark.parametrize("count, jobs, want", [
    ((3, 3), None, 3), ((41, 41), None, 4), ((101, 101), None, 4), ((151, 151), None, 5),
    ((101, 101), 101, 101),
    ((7, 5), 2, 2), ((3, 1), 8, 3), ((1, 50), None, 1)])
def test_column_jobs_deal_every_column_once(count, jobs, want):
    cfg = _cfg(studies__tiny__grid__0__count=count[0], studies__tiny__grid__1__count=count[1])
    if jobs is not None:
        cfg["studies"]["tiny"]["column_jobs"] = jobs
    st = SP.load_studies(cfg)["tiny"]
    assert st.n_jobs == want
    dealt = [st.job_columns(k) for k in range(st.n_jobs)]
    assert sorted(c for cols in dealt for c in cols) == list(range(st.n_cols))
    assert all(cols == tuple(range(k, st.n_cols, want)) for k, cols in enumerate(dealt))
    with pytest.raises(ValueError, match="column job"):
        st.job_columns(st.n_jobs)
    # the layout is no part of the computation: same hash, same job spec
    assert st.config_hash == SP.load_studies(_cfg(
        studies__tiny__grid__0__count=count[0],
        studies__tiny__grid__1__count=count[1]))["tiny"].config_hash
    assert SP.load_studies(BASE)["paper"].n_jobs == 1


def test_grouping_columns_changes_no_row(tiny, spine):
    """Columns 0 and 2 solved in one job (threads shared) give the rows of two
    single-column jobs, in (col, row) order."""
    both = SF.solve_columns(tiny, [2, 0], [spine[2], spine[0]], threads=2)
    alone = SF.solve_column(tiny, 0, spine[0]) + SF.solve_column(tiny, 2, spine[2])
    assert [(r["col"], r["row"]) for r in both] == [(c, j) for c in (0, 2) for j in range(3)]
    assert all(_same(a, b) for a, b in zip(_strip(both), _strip(alone)))
    with pytest.raises(ValueError, match="spine record is for col 0, not 2"):
        SF.solve_columns(tiny, [2], [spine[0]])


def test_spine_rows(tiny, spine):
    assert [r["col"] for r in spine] == [0, 1, 2]
    assert all(r["row"] is None and r["status"] == "ok" for r in spine)
    assert [r["alpha"] for r in spine] == list(tiny.axes[0].values())
    assert all(r["W"] == tiny.seed_values()["W"] for r in spine)


def test_threads_do_not_change_results(tiny, seed_rec, spine):
    assert _strip(SF.solve_spine(tiny, seed_rec, threads=1)) == _strip(spine)
    one = SF.solve_column(tiny, 2, spine[2], threads=1)
    two = SF.solve_column(tiny, 2, spine[2], threads=2)
    assert all(_same(a, b) for a, b in zip(_strip(one), _strip(two)))


def test_column_rows_and_lost_branch(tiny, spine):
    rows = SF.solve_column(tiny, 1, spine[1], threads=2)
    assert [r["row"] for r in rows] == [0, 1, 2]
    lost, mid, top = rows
    # W = 0.24 lies past a mid-swing scuff near W ~ 0.26: a row with the reason, no gait.
    assert lost["status"] == "not_reached" and not lost["stable"]
    assert "continuation stopped" in lost["reason"]
    assert lost.get("phi") is None and lost.get("max_abs_eigenvalue") is None
    for r in (mid, top):
        assert r["status"] == "ok"
        assert r["stable"] == (r["max_abs_eigenvalue"] < 1 and r["min_clearance"] > 0
                               and r["min_normal_force"] > 0)
        assert r["eig_abs_0"] == r["max_abs_eigenvalue"]
        mods = [r[f"eig_abs_{k}"] for k in range(8)]
        assert mods == sorted(mods, reverse=True)
        assert all(abs(math.hypot(r[f"eig_re_{k}"], r[f"eig_im_{k}"]) - mods[k]) < 1e-12
                   for k in range(8))
    # The spine point's gait solved directly (no continuation) agrees.
    direct = solve_gait("coleman2001", {"alpha": 0.07, "W": 0.42}).fixed_point
    assert top["max_abs_eigenvalue"] == pytest.approx(direct.max_abs_eigenvalue, abs=1e-9)


def test_failed_spine_point_gives_not_reached_column(tiny, spine):
    bad = dict(spine[0], status="not_reached", reason="fold at alpha=0.01")
    rows = SF.solve_column(tiny, 0, bad)
    assert [r["status"] for r in rows] == ["not_reached"] * 3
    assert all("no spine gait at col=0" in r["reason"] and "fold at alpha=0.01" in r["reason"]
               for r in rows)
    failed_seed = dict(SF.solve_seed(tiny), status="fell", reason="walker fell")
    sp = SF.solve_spine(tiny, failed_seed)
    assert [r["status"] for r in sp] == ["not_reached"] * 3
    assert all("no seed gait: fell: walker fell" in r["reason"] for r in sp)


def test_invalid_parameters_end_the_branch(tiny, seed_rec):
    """R1 must be < 1: the branch reaches 0.2, meets an invalid point, stops."""
    base = tiny.seed_values()
    targets = [SC.Target(0, j, dict(base, R1=v), f"R1={v}") for j, v in
               enumerate([0.125, 1.2, 0.13])]
    recs = SF.follow_branch(tiny, SR.params_of(seed_rec), SR.state_of(seed_rec), "seed",
                           targets)
    assert [r["status"] for r in recs] == ["ok", "invalid_parameters", "not_reached"]
    assert "R1" in recs[1]["reason"]
    assert recs[1]["R1"] == 1.2                      # the grid point's values are kept
    assert "invalid parameters" in recs[2]["reason"]


def test_aggregate_checks_completeness(tiny):
    """The aggregate sorts the parts' rows by (col, row), labels them with the study,
    and refuses a grid with a point missing or twice."""
    from passivewalk.study.aggregate import aggregate_table
    from passivewalk.study.dataset import records_to_table

    base = dict(tiny.seed_values(), status="ok", reason="", stable=False, iterations=0,
                continuation_steps=0, seconds=0.0)
    n_cols, n_rows = tiny.n_cols, tiny.n_rows
    parts = [records_to_table([dict(base, col=i, row=j, seconds=float(10 * i + j))
                               for j in reversed(range(n_rows))], None, partitioned=True)
             for i in reversed(range(n_cols))]
    table = aggregate_table(tiny, parts, {"kind": "aggregate"})
    assert list(zip(table["col"].to_pylist(), table["row"].to_pylist())) == \
        [(i, j) for i in range(n_cols) for j in range(n_rows)]
    assert table["seconds"].to_pylist() == [float(10 * i + j) for i in range(n_cols)
                                            for j in range(n_rows)]
    assert set(table["study"].to_pylist()) == {"tiny"}
    assert table.schema.metadata is not None
    with pytest.raises(ValueError, match="incomplete"):
        aggregate_table(tiny, parts[:-1], None)
    with pytest.raises(ValueError, match="incomplete"):
        aggregate_table(tiny, parts + parts[:1], None)


def test_column_of_gridless_study_is_the_seed(studies):
    paper = studies["paper"]
    seed = SF.solve_seed(paper)
    [row] = SF.solve_column(paper, 0, seed)
    assert row["col"] == 0 and row["row"] == 0
    assert row["max_abs_eigenvalue"] == seed["max_abs_eigenvalue"]
    with pytest.raises(ValueError):
        SF.solve_column(paper, 1, seed)


def test_basin_slice_of_the_seed(studies):
    spec = SS.load_basins(BASE, studies)["b"]
    assert SS.BasinSpec.from_dict(spec.to_dict()) == spec
    seed = SF.solve_seed(studies["paper"])
    table, settings = SPR.solve_basin(spec, studies["paper"], seed)
    assert len(table) == 9 and settings["n_steps"] == 40
    centre = table[(table.i_a == 1) & (table.i_b == 1)]
    assert list(centre.outcome) == ["converged"]
    failed = dict(seed, status="fell", reason="walker fell")
    table, _ = SPR.solve_basin(spec, studies["paper"], failed)
    assert set(table.outcome) == {"invalid"} and set(table.status) == {"no_gait"}
    assert table.reason.str.contains("no seed gait: fell").all()


def test_default_solver_follows_past_a_scuff():
    cfg = _cfg()
    del cfg["solver"]                      # default: allow_scuff = True
    st = SP.load_studies(cfg)["tiny"]
    assert st.solver.allow_scuff is True
    seed = SF.solve_seed(st)
    spine = SF.solve_spine(st, seed)
    rows = SF.solve_column(st, 1, spine[1])
    lost = rows[0]
    assert lost["status"] == "ok" and lost["min_clearance"] < 0 and not lost["stable"]
