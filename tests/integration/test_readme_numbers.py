"""The physical numbers the README and docs/ quote are what the commands they name print.

Each claim is recomputed here from the documented command (run in-process through
the CLI or its front door) and compared at the digits the text prints: the
reproduction table (verbatim but for the residual, rounding noise), the eigenvalue
moduli of the paper's gait, the friction it needs, and the foot-shape table (README);
the located and the sampled least normal force (docs/numerics.md) and the paper's
tensor's triangle excess (docs/model.md).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from passivewalk.cli.main import main
from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
NUMERICS = (ROOT / "docs" / "numerics.md").read_text(encoding="utf-8")
MODEL = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")


def _run(capsys, *argv) -> str:
    capsys.readouterr()
    assert main(list(argv)) == 0
    return capsys.readouterr().out


def _section(title: str) -> str:
    i = README.index(title)
    j = README.find("\n## ", i + len(title))
    return README[i:j if j > 0 else None]


def test_reproduction_table_is_what_reproduce_prints(capsys):
    block = re.search(r"`passivewalk reproduce`.*?\n```\n(.*?)```", README, flags=re.S).group(1)
    out = _run(capsys, "reproduce")
    norm = lambda s: [re.sub(r"residual [0-9.e+-]+", "residual R", ln.rstrip())
                      for ln in s.strip().splitlines()]
    assert norm(block) == norm(out)
    res = float(re.search(r"residual ([0-9.e+-]+)", out).group(1))
    assert res <= 1e-12


@pytest.fixture(scope="module")
def paper_json():
    import io
    from contextlib import redirect_stdout
    buf = io.StringIO()
    with redirect_stdout(buf):
        assert main(["fixed-point", "--json"]) == 0
    return json.loads(buf.getvalue())


def test_eigenvalue_moduli(paper_json):
    text = _section("## The result it reproduces")
    m = re.search(r"two complex pairs of modulus ([0-9.]+) and\s+([0-9.]+), a pair of modulus "
                  r"([0-9.]+), a real ([−-][0-9.]+)", text)
    assert m, "eigenvalue sentence not found"
    ev = np.array([complex(*z) for z in paper_json["eigenvalues"]])
    pairs = sorted({round(abs(z), 7) for z in ev if abs(z.imag) > 1e-12}, reverse=True)
    real = [z.real for z in ev if abs(z.imag) <= 1e-12 and abs(z) > 1e-9]
    assert [float(m.group(i)) for i in (1, 2, 3)] == pairs
    assert float(m.group(4).replace("−", "-")) == round(real[0], 7)


def test_friction_required_of_the_paper_gait(paper_json):
    m = re.search(r"friction_required = ([0-9.]+)\*\* during stance \(at\s+τ = ([0-9.]+)\) "
                  r"and ([0-9.]+) at the heelstrike", README)
    assert m, "friction sentence not found"
    assert float(m.group(1)) == round(paper_json["friction_required"], 7)
    assert float(m.group(3)) == round(paper_json["impulse_friction_required"], 7)


FEET = {"disc R1 = 0.1236 (paper)": [], "torus R1 = 0.1236, R2 = 0.02": ["--set", "R2=0.02"],
        "torus R1 = R2 = 0.06": ["--set", "R1=0.06", "--set", "R2=0.06"]}


@pytest.mark.parametrize("label", FEET)
def test_foot_shape_table(capsys, label):
    row = re.search(r"^\| " + re.escape(label) + r" \|(.*)\|$", README, flags=re.M)
    assert row, label
    period, rho, clear, mu, stable = [c.strip() for c in row.group(1).split("|")]
    d = json.loads(_run(capsys, "fixed-point", *FEET[label], "--json"))
    assert float(period) == round(d["period"], 7)
    assert float(rho) == round(d["max_abs_eigenvalue"], 7)
    assert float(clear) == round(d["min_clearance"], 7)
    assert float(mu) == round(d["friction_required"], 5)
    assert stable == ("yes" if d["stable"] else "no")


def test_least_normal_force_located_and_sampled(paper_json):
    m = re.search(r"`min_normal_force` ([0-9.]+) and\s+`min_normal_force_at_steps` ([0-9]+\.[0-9]+)", NUMERICS)
    assert m, "normal-force sentence not found in docs/numerics.md"
    assert float(m.group(1)) == round(paper_json["min_normal_force"], 7)
    assert float(m.group(2)) == round(paper_json["min_normal_force_at_steps"], 7)


def test_triangle_excess_of_the_paper_tensor():
    """docs/model.md's excess, recomputed from the principal moments (not the warning's text)."""
    from passivewalk import get_preset
    m = re.search(r"I3 ≤ I1 \+ I2, by ([0-9.]+e-[0-9]+)", MODEL)
    assert m, "triangle sentence not found in docs/model.md"
    eig = np.linalg.eigvalsh(get_preset("coleman2001").params.inertia_tensor())
    excess = eig[2] - eig[0] - eig[1]
    assert float(m.group(1)) == float(f"{excess:.1e}")


def test_printed_fixed_point_maps_to_itself():
    """docs/model.md: one step from the paper's printed q* lands within the stated distance."""
    from passivewalk import Walker, get_preset
    m = re.search(r"to within ([0-9.]+e-[0-9]+) in every component:\n\n```bash\npassivewalk step "
                  r"--state (\S+)\n", MODEL)
    assert m, "fixed-point sentence not found in docs/model.md"
    pre = get_preset("coleman2001")
    x = np.array([float(v) for v in m.group(2).split(",")])
    assert np.allclose(x, pre.state)                       # the printed q*, as the preset has it
    r = Walker(pre.params).step(x)
    assert r.status == "ok", r.reason
    dist = float(np.max(np.abs(np.asarray(r.state) - x)))
    assert float(m.group(1)) == float(f"{dist:.1e}")
