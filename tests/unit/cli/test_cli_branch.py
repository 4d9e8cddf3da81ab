"""``passivewalk branch``: JSON shape, strict JSON, bad input."""

import json

from passivewalk.cli import main


def test_branch_json(capsys):
    rc = main(["branch", "--param", "Zcm", "--to", "0.1", "--no-period-two", "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert set(d) == {"points", "events"}
    types = [e["type"] for e in d["events"]]
    assert "neimark_sacker" in types and "static_stability" in types and types.count("end") == 1
    for e in d["events"]:
        assert {"type", "param", "value", "eigenvalue", "state", "period"} <= set(e)
        assert e["param"] == "Zcm" and len(e["eigenvalue"]) == 2 and len(e["state"]) == 8
    assert all(0.1 - 1e-12 <= p["Zcm"] <= 0.3137 + 1e-12 for p in d["points"])
    assert {p["point_type"] for p in d["points"]} >= {"seed", "regular", "neimark_sacker"}


def test_branch_bad_input(capsys):
    assert main(["branch", "--param", "nope"]) == 2
    assert "unknown parameter" in capsys.readouterr().err
    assert main(["branch", "--param", "W", "--to", "0.3624"]) == 2


def test_branch_text_and_plot(tmp_path, capsys):
    stem = tmp_path / "zcm"
    rc = main(["branch", "--param", "Zcm", "--to", "0.12", "--no-period-two", "--plot", str(stem)])
    out = capsys.readouterr().out
    assert rc == 0 and "neimark_sacker" not in out and "static_stability" in out
    for name in ("zcm.png", "zcm.svg", "zcm_eigenvalues.png", "zcm_eigenvalues.svg"):
        assert (tmp_path / name).stat().st_size > 1000
