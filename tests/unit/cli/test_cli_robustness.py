"""``passivewalk robustness`` (and ``fixed-point --state``): the JSON object against
direct calls of the analyses functions, bad input, no gait."""

import json

import numpy as np
import pytest

from passivewalk.analyses.robustness.linear import linear_robustness, pseudospectral_radius
from passivewalk.analyses.robustness.sensitivity import floor_sensitivity, gait_sensitivity
from passivewalk.analyses.robustness.tolerance import build_tolerance
from passivewalk.cli import main


def _strict(text):
    return json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))


@pytest.mark.slow
def test_robustness_json_matches_the_analyses(capsys, walker, gait, preset):
    rc = main(["robustness", "--random", "20", "--seed", "4", "--json"])
    d = _strict(capsys.readouterr().out)
    assert rc == 0 and d["status"] == "ok"
    assert set(d) == {"params", "state", "period", "max_abs_eigenvalue", "kappa", "growth",
                      "growth_n", "rho_1e_3", "rho_1e_2", "linear_status", "linear_reason",
                      "gsn", "gsn_parts", "gsn_status", "gsn_reason", "B", "D",
                      "build_tolerance", "status", "reason"}
    assert d["state"] == pytest.approx(list(gait.state), abs=1e-12)
    lin = linear_robustness(gait.jacobian)
    for key in ("max_abs_eigenvalue", "kappa", "growth", "rho_1e_3", "rho_1e_2"):
        assert d[key] == pytest.approx(getattr(lin, key), rel=1e-9), key
    assert d["growth_n"] == lin.growth_n == 2
    assert d["rho_1e_2"] == pytest.approx(pseudospectral_radius(gait.jacobian, 1e-2).rho,
                                          rel=1e-9)
    gs = gait_sensitivity(walker, gait)
    assert d["gsn"] == pytest.approx(gs.gsn, rel=1e-9)
    assert d["gsn_parts"] == pytest.approx(gs.by_indicator(), rel=1e-9)
    fs = floor_sensitivity(walker, gait.state)
    assert d["B"] == pytest.approx(list(fs.B), rel=1e-9, abs=1e-12)
    assert d["D"] == pytest.approx(list(fs.D), rel=1e-9)
    bt = build_tolerance(preset.params, gait.state, 1e-3, n_random=20, seed=4)
    t = d["build_tolerance"]
    assert t["n_random"] == 20 and t["seed"] == 4 and t["delta"] == 1e-3
    for key in ("nominal", "worst", "random_median"):
        assert t[key] == pytest.approx(getattr(bt, key), rel=1e-9), key
    assert t["worst_relative"] == pytest.approx(bt.worst_relative, rel=1e-6)
    assert t["worst_params"] == pytest.approx(bt.worst_params, rel=1e-9)
    assert t["worst"] >= t["random_median"] and t["worst"] >= t["nominal"]


def test_fixed_point_state_is_newton_without_continuation(capsys, gait):
    q = ",".join(repr(float(v)) for v in gait.state)
    assert main(["fixed-point", "--set", "alpha=0.0705", "--state", q, "--json"]) == 0
    d = _strict(capsys.readouterr().out)
    assert d["continuation_steps"] == 0 and d["params"]["alpha"] == 0.0705
    # the same gait as by continuation from the preset
    assert main(["fixed-point", "--set", "alpha=0.0705", "--json"]) == 0
    c = _strict(capsys.readouterr().out)
    assert c["continuation_steps"] >= 1
    assert np.allclose(d["state"], c["state"], atol=1e-10)


@pytest.mark.parametrize("argv, needle", [
    (["robustness", "--state", "1,2,3"], "--state"),
    (["robustness", "--state", "1,2,3,4,5,6,7,x"], "--state"),
    (["robustness", "--delta", "-1e-3"], "--delta"),
    (["robustness", "--set", "nope=1"], "unknown parameter"),
    (["fixed-point", "--state", "1,2"], "--state"),
])
def test_bad_input_exits_2_naming_it(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1


def test_no_gait_exits_1_with_the_reason(capsys):
    rc = main(["robustness", "--state", "0.1,0.1,-0.16,3.4,0,0,0.47,-0.39", "--json"])
    d = _strict(capsys.readouterr().out)
    assert rc == 1 and d["status"] != "ok" and d["reason"]
