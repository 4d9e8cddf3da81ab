"""Every argument check of the analyses shown rejecting, naming what is wrong (the
workflow validates configs before it gets here, so these checks never fire there).
"""

from __future__ import annotations

import numpy as np
import pytest

from passivewalk.analyses.basin import slice_grid
from passivewalk.analyses.optimize.objective import Problem, make_problem
from passivewalk.analyses.optimize.run import optimize, problem_from_config
from passivewalk.analyses.optimize.space import SearchSpace
from passivewalk.analyses.rays import _resolve_scales, ray_radii
from passivewalk.analyses.section import (classify_states, coord_index, fixed_point_state,
                                          progress_callback, project_to_section)
from passivewalk.analyses.trajectory import simulate_gait
from passivewalk.model.parameters import ParameterError, get_preset

PAPER = get_preset("coleman2001")
XS = np.array(PAPER.state)


@pytest.mark.parametrize("coord,want", [("phi", 0), ("dtheta_sw", 7), (0, 0), (7, 7),
                                        (np.int64(3), 3)])
def test_coord_index_accepts(coord, want):
    assert coord_index(coord) == want


@pytest.mark.parametrize("coord,words", [(8, "0..7"), (-1, "0..7"), ("theta", "unknown coordinate")])
def test_coord_index_rejects(coord, words):
    with pytest.raises(ValueError, match=words):
        coord_index(coord)


@pytest.mark.parametrize("x", [np.zeros(7), [np.nan] * 8, [[0.0] * 8]])
def test_fixed_point_state_rejects(x):
    with pytest.raises(ValueError, match="8 finite numbers"):
        fixed_point_state(x)


def test_progress_callback():
    assert progress_callback(None) is None and progress_callback(False) is None
    f = lambda m: None
    assert progress_callback(f) is f and callable(progress_callback(True))
    with pytest.raises(TypeError, match="progress must be"):
        progress_callback("yes")


def test_section_projection_rejects():
    with pytest.raises(ValueError, match="8 components"):
        project_to_section(np.zeros(7), PAPER.params)
    with pytest.raises(ValueError, match="configuration coordinate"):
        project_to_section(XS, PAPER.params, solve_for="dphi")
    sp = project_to_section(np.full(8, np.nan), PAPER.params)
    assert not sp.valid and sp.reason


@pytest.mark.parametrize("kw,words", [
    ({"coord_b": "psi"}, "must differ"), ({"coord_a": "theta_sw"}, "solved from the section"),
    ({"n_a": 0}, "n_a must be a positive integer"), ({"n_b": 2.0}, "n_b must be a positive"),
])
def test_slice_grid_rejects(kw, words):
    args = dict(coord_a="psi", range_a=(-0.01, 0.01), n_a=2, coord_b="dpsi",
                range_b=(-0.01, 0.01), n_b=2)
    args.update(kw)
    with pytest.raises(ValueError, match=words):
        slice_grid(XS, PAPER.params, args.pop("coord_a"), args.pop("range_a"), args.pop("n_a"),
                   args.pop("coord_b"), args.pop("range_b"), args.pop("n_b"))


@pytest.mark.parametrize("kw,words", [
    ({"coords": ["theta_sw"]}, "cannot be a ray coordinate"), ({"coords": []}, "no coordinates"),
    ({"k": 0}, "k must be a positive integer"), ({"r_max": 0.0}, "r_max must be > 0"),
    ({"n_samples": 0}, "n_samples >= 1"), ({"n_bisect": -1}, "n_bisect >= 0"),
])
def test_ray_radii_rejects(kw, words):
    with pytest.raises(ValueError, match=words):
        ray_radii(XS, PAPER.params, **kw)


@pytest.mark.parametrize("scales,words", [("wide", "scales must be 'gait'"),
                                          (np.ones(7), "8 components"),
                                          (np.r_[np.ones(7), 0.0], "positive finite"),
                                          (np.r_[np.ones(7), np.inf], "positive finite")])
def test_ray_scales_reject(scales, words):
    with pytest.raises(ValueError, match=words):
        _resolve_scales(scales, XS, PAPER.params, None)


def test_ray_scales_accept():
    np.testing.assert_array_equal(_resolve_scales("unit", XS, PAPER.params, None), np.ones(8))
    s = _resolve_scales({"psi": 2.0}, XS, PAPER.params, None)
    assert s[1] == 2.0 and s.sum() == 9.0


@pytest.mark.parametrize("kw,words", [({"n_steps": 0}, "n_steps must be >= 1"),
                                      ({"conv_tol": 0.0}, "conv_tol must be a positive"),
                                      ({"conv_tol": np.inf}, "conv_tol must be a positive")])
def test_classify_states_rejects(kw, words):
    args = {"n_steps": 1, "conv_tol": 1e-3, **kw}
    with pytest.raises(ValueError, match=words):
        classify_states(XS[None, :], PAPER.params, XS, **args)


def test_simulate_gait_rejects():
    with pytest.raises(ValueError, match="n_steps must be >= 1"):
        simulate_gait(PAPER.params, XS, 0)


@pytest.mark.parametrize("kw,words", [
    ({"start_state": (0.0,) * 7}, "start state"), ({"start_state": (np.nan,) * 8}, "start state"),
    ({"min_clearance": np.nan}, "min_clearance must be a finite"),
    ({"static_margin": "0"}, "static_margin must be a finite"),
    ({"path_step": 0.0}, "path_step must be in"), ({"path_step": 1.5}, "path_step must be in"),
])
def test_problem_rejects(kw, words):
    space = SearchSpace(free=("W",), base=PAPER.params)
    args = {"space": space, "start_state": tuple(PAPER.state), **kw}
    with pytest.raises(ParameterError, match=words):
        Problem(**args)


@pytest.mark.parametrize("free,bounds,words", [
    (("R2",), {}, "not a parameter one can free"), (("Foo",), {}, "not a parameter"),
    (("W",), {"Foo": (0, 1)}, "unknown name"), (("W",), {"W": (0.5, 0.1)}, "need LO <= HI"),
])
def test_search_space_rejects(free, bounds, words):
    with pytest.raises(ParameterError, match=words):
        SearchSpace(free=free, base=PAPER.params, bounds=bounds)


def test_search_space_start_and_bounds_checks():
    sp = SearchSpace(free=("W",), base=PAPER.params, bounds={"W": (0.5, 0.6)})
    with pytest.raises(ParameterError, match="outside its box"):
        sp.check_start()
    SearchSpace(free=("W",), base=PAPER.params, bounds={"W": (0.3, 0.4)}).check_start()
    with pytest.raises(ParameterError, match="not a free variable"):
        sp.check_bounds_used(["alpha"])
    sp.check_bounds_used(["W"])


@pytest.mark.parametrize("cfg,words", [
    ({"free": ["W"], "colour": 1}, "unknown key 'colour'"), ({}, "'free' is required"),
    ({"free": ["W"], "bounds": {"W": 0.3}}, "bounds.W must be"),
    ({"free": "W", "bounds": {"W": [0.5, 0.6]}}, "outside its box"),
])
def test_problem_from_config_rejects(cfg, words):
    with pytest.raises(ParameterError, match=words):
        problem_from_config(cfg)


def test_optimize_needs_a_start():
    with pytest.raises(ValueError, match="starts must be >= 1"):
        optimize(make_problem(["W"]), starts=0, progress=None)


@pytest.mark.parametrize("text,words", [
    ("alpha=0.2", "expected NAME=LO:HI"), ("alpha0.1:0.2", "expected NAME=LO:HI"),
    ("Foo=0:1", "unknown name 'Foo'; known: alpha, R1, W"), ("alpha=a:b", "not numbers: 'a:b'"),
    ("alpha=0.1:0.2:0.3", "not numbers"), ("alpha=0.3:0.1", "need finite LO <= HI"),
    ("alpha=0:inf", "need finite LO <= HI"),
])
def test_parse_bound_rejects_naming_the_problem(text, words):
    from passivewalk.analyses.optimize.space import parse_bound
    with pytest.raises(ParameterError, match=words):
        parse_bound(text)


def test_parse_bound_accepts_an_empty_interval_and_spaces():
    from passivewalk.analyses.optimize.space import parse_bound
    assert parse_bound(" W =0.3:0.3") == ("W", (0.3, 0.3))


def test_stderr_progress(capsys):
    from passivewalk.analyses.optimize.run import stderr_progress
    stderr_progress("evaluation 3: ok")
    out = capsys.readouterr()
    assert out.err == "evaluation 3: ok\n" and out.out == ""


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_write_history_format_and_no_index(tmp_path, suffix):
    import pandas as pd
    from passivewalk.analyses.optimize.run import write_history
    df = pd.DataFrame({"evaluation": [2, 1], "fitness": [0.5, 0.25]}, index=[7, 9])
    path = tmp_path / f"h{suffix}"
    assert write_history(df, str(path)) == str(path)
    back = pd.read_parquet(path) if suffix == ".parquet" else pd.read_csv(path)
    assert list(back.columns) == ["evaluation", "fitness"] and list(back.index) == [0, 1]
    assert back.to_dict("list") == {"evaluation": [2, 1], "fitness": [0.5, 0.25]}
    assert (path.read_bytes()[:4] == b"PAR1") == (suffix == ".parquet")
