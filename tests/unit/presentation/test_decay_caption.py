"""The decay figure and its caption state numbers that are recomputed here.

The decay job runs in-process on the paper's gait; the caption's late rates and
max|lambda| are compared with values computed from the job's table directly
(the distance at the last step over the distance half-way, per step) and with the
gait's eigenvalues; the figure's dashed lines are checked to be C max|lambda|^n
fitted through the second half of each curve.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from passivewalk.study.dataset import read_metadata, read_table
from passivewalk.jobs import decay as JD
from passivewalk.jobs import grid as JG
from passivewalk.presentation import figures as F
from passivewalk.presentation._report_items import _decay
from passivewalk.study import plan as SP
from passivewalk.study import specs as SS

PERTS = [{"psi": 0.002}, {"dphi": 0.01}, {"dtheta_st": 0.02}]


@pytest.fixture(scope="module")
def decay_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("decay")
    cfg = {"studies": {"paper": {"seed": {"preset": "coleman2001"}}},
           "gaits": {"paper": {"decay": {"n_steps": 24, "perturbations": PERTS}}}}
    studies = SP.load_studies(cfg)
    spec = studies["paper"].to_dict()
    gait = SS.load_gaits(cfg, studies)["paper"].to_dict()
    seed, path = str(d / "seed.parquet"), str(d / "decay.parquet")
    JG.run_seed(spec, seed)
    JD.run_decay(spec, gait, seed, path)
    return read_table(path).to_pandas(), read_metadata(path), path


def _second_half_rate(d: pd.DataFrame) -> float:
    d = d[np.isfinite(d["dist_max"]) & (d["dist_max"] > 0)].reset_index(drop=True)
    mid = len(d) // 2
    a, b = d.iloc[mid], d.iloc[-1]
    return float(np.exp((np.log(b["dist_max"]) - np.log(a["dist_max"]))
                        / (b["step"] - a["step"])))


class _Ctx:
    def __init__(self, frame, md):
        self._f, self._m = frame, md

    def frame(self, src):
        return self._f

    def meta(self, src):
        return self._m

    def figure(self, item, caption):
        return caption


def test_caption_numbers_are_the_tables(decay_run, gait):
    frame, md, path = decay_run
    cap = _decay(_Ctx(frame, md), {"name": "paper", "sources": [path]})
    labels = list(frame.groupby("label", sort=False).groups)
    assert len(labels) == len(PERTS)
    found = dict(re.findall(r"(\S+) \(\d+ steps, late rate ([0-9.]+) per step\)", cap))
    assert set(found) == set(labels), cap
    for lab, d in frame.groupby("label", sort=False):
        want = _second_half_rate(d)
        assert float(found[lab]) == pytest.approx(round(want, 3), abs=1e-12), lab
        assert md["late_rates"][lab] == pytest.approx(want, rel=1e-12)
    rho = float(re.search(r"max\|λ\| = ([0-9.]+)\.", cap).group(1))
    assert rho == round(float(np.max(np.abs(gait.eigenvalues))), 4)
    assert md["max_abs_eigenvalue"] == pytest.approx(gait.max_abs_eigenvalue, abs=1e-10)
    steps = re.findall(r"\((\d+) steps, late", cap)
    assert steps == [str(len(d) - 1) for _, d in frame.groupby("label", sort=False)]


def test_figure_fits_through_the_second_half(monkeypatch, tmp_path):
    rho = 0.8
    n = np.arange(20)
    # a transient of 0.5 per step, then rho per step from step 10 on (= n[len // 2])
    d = np.where(n <= 10, 0.5 ** n, 0.5 ** 10 * rho ** (n - 10))
    frame = pd.DataFrame({"step": n, "dist_max": d})
    captured = {}

    def grab(fig, stem, formats=(), dpi=150):
        captured["fig"] = fig
        return []

    monkeypatch.setattr(F, "save_figure", grab)
    F.plot_decay({"a": frame}, rho, tmp_path / "x")
    ax = captured["fig"].axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--" and len(ln.get_xdata())]
    assert len(dashed) == 1
    y = np.asarray(dashed[0].get_ydata(), float)
    late = n >= 10
    np.testing.assert_allclose(y[late], d[late], rtol=1e-10)
    assert not np.allclose(y[~late], d[~late], rtol=1e-3)
