"""Figures are produced from a tiny study (PNG and SVG, well-formed)."""

import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from passivewalk.presentation import figures as F
from passivewalk.analyses.basin import perturbation_decay, ray_radii, slice_grid
from passivewalk.cli import main
from passivewalk.analyses.trajectory import simulate_gait

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def colour_fraction(png) -> float:
    """Fraction of a PNG's pixels that are coloured (saturation > 0.15): the data.
    Axes, ticks, text and background are black, white or grey, so a figure whose
    data were not drawn scores ~0."""
    import matplotlib.image as mpimg
    img = mpimg.imread(png)[..., :3].astype(float)
    sat = img.max(axis=2) - img.min(axis=2)
    return float(np.mean(sat > 0.15))


def _check(paths, formats=("png", "svg"), min_colour=0.005):
    """Well-formed files (PNG magic, SVG root) that show data: the decoded PNG is not
    blank and has coloured (data) pixels; the SVG has drawn paths."""
    assert [p.suffix for p in paths] == [f".{f}" for f in formats]
    for p in paths:
        assert p.exists() and p.stat().st_size > 1000, p
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == PNG_MAGIC
            frac = colour_fraction(p)
            assert frac > min_colour, f"{p}: only {frac:.4f} of the pixels show data"
        else:
            root = ET.parse(p).getroot()
            assert root.tag.endswith("svg")
            drawn = [e for e in root.iter() if e.tag.endswith(("path", "image", "use"))]
            assert len(drawn) > 20, f"{p}: {len(drawn)} drawn elements"


@pytest.fixture(scope="module")
def params(preset):
    return preset.params


@pytest.fixture(scope="module")
def tiny_slice(params, gait):
    return slice_grid(gait, params, "theta_st", (-0.06, 0.06), 3, "dtheta_st", (-0.1, 0.1), 3,
                      n_steps=80)


@pytest.fixture(scope="module")
def tiny_rays(params, gait):
    return ray_radii(gait, params, k=4, seed=1, n_samples=3, n_bisect=1, n_steps=80)


def test_basin_slice_figure(tiny_slice, tmp_path):
    _check(F.plot_basin_slice(tiny_slice.table, tmp_path / "slice", dpi=40))


def test_basin_slice_figure_from_saved_table(tiny_slice, tmp_path):
    # the figure needs only the table (e.g. read back from a file)
    path = tmp_path / "slice.csv"
    tiny_slice.table.to_csv(path, index=False)
    _check(F.plot_basin_slice(pd.read_csv(path), tmp_path / "again", dpi=40, formats=("png",)),
           ("png",))


def test_ray_radii_figure(tiny_rays, tmp_path):
    _check(F.plot_ray_radii(tiny_rays.rays, tmp_path / "rays", dpi=40))


def test_gait_figure(params, gait, tmp_path):
    traj = simulate_gait(params, gait.state, 2, samples_per_step=40)
    _check(F.plot_gait(traj, tmp_path / "fig2", title="paper", dpi=40))


def test_eigenvalue_figure(gait, preset, tmp_path):
    _check(F.plot_eigenvalues(gait.eigenvalues, tmp_path / "eig", dpi=40,
                              reference=preset.max_abs_eigenvalue))


def test_decay_figure(params, gait, tmp_path):
    d = perturbation_decay(gait, params, {"psi": 0.002}, n_steps=10)
    _check(F.plot_decay({"psi": d}, gait.max_abs_eigenvalue, tmp_path / "decay", dpi=40))


def _grid_table():
    rows = []
    for a in np.linspace(0.06, 0.08, 4):
        for w in np.linspace(0.3, 0.4, 3):
            lam = 0.84 + (a - 0.07) * 20
            ok = not (a > 0.075 and w > 0.35)
            rows.append(dict(alpha=a, W=w, status="ok" if ok else "not_converged",
                             max_abs_eigenvalue=lam if ok else np.nan, period=1 + a,
                             min_clearance=0.003, stable=bool(ok and lam < 1)))
    return pd.DataFrame(rows)


def test_stability_map_2d_and_1d(tmp_path):
    df = _grid_table()
    _check(F.plot_stability_map(df, "alpha", "W", tmp_path / "map", dpi=40,
                                reference={"alpha": 0.0702, "W": 0.3624}))
    _check(F.plot_stability_map(df[df.W == 0.3], "alpha", None, tmp_path / "map1d", dpi=40,
                                reference=(0.0702,)))
    with pytest.raises(ValueError):
        F.plot_stability_map(df, "alpha", "W", tmp_path / "none", quantities=("nope",))


def test_svg_is_deterministic(gait, tmp_path):
    a = F.plot_eigenvalues(gait.eigenvalues, tmp_path / "a", formats=("svg",))[0]
    b = F.plot_eigenvalues(gait.eigenvalues, tmp_path / "b", formats=("svg",))[0]
    assert a.read_bytes() == b.read_bytes()


def test_cli_plot_gait_and_basin_slice(tmp_path, capsys):
    stem = tmp_path / "g"
    assert main(["plot-gait", "--out", str(stem), "--format", "png"]) == 0
    out = capsys.readouterr().out
    assert "g.png" in out and "g_eigenvalues.png" in out
    assert (tmp_path / "g.png").exists() and (tmp_path / "g_eigenvalues.png").exists()
    for name in ("g.png", "g_eigenvalues.png"):
        assert colour_fraction(tmp_path / name) > 0.005, name
    stem = tmp_path / "s"
    assert main(["basin-slice", "--n-a", "3", "--n-b", "3", "--steps", "80", "--out", str(stem),
                 "--format", "png", "--quiet"]) == 0
    assert colour_fraction(tmp_path / "s.png") > 0.05      # the coloured outcome cells
    t = pd.read_csv(tmp_path / "s.csv")
    assert len(t) == 9 and t.loc[4, "outcome"] == "converged"
    assert main(["basin-slice", "--a", "theta_sw", "--n-a", "3", "--n-b", "3",
                 "--out", str(stem), "--quiet"]) == 2


def _drawn_figures(monkeypatch):
    """Record every matplotlib Figure saved (to read the data in its axes)."""
    import matplotlib.figure
    saved = []
    orig = matplotlib.figure.Figure.savefig

    def spy(self, *a, **k):
        saved.append(self)
        return orig(self, *a, **k)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", spy)
    return saved


def _plotted_points(fig):
    """Every (x, y) point drawn as a line vertex or scatter offset in fig's axes."""
    pts = []
    for ax in fig.axes:
        for ln in ax.get_lines():
            pts.append(np.column_stack([ln.get_xdata(), ln.get_ydata()]).astype(float))
        for c in ax.collections:
            off = np.asarray(c.get_offsets(), dtype=float)
            if off.size:
                pts.append(off.reshape(-1, 2))
    return np.vstack(pts) if pts else np.empty((0, 2))


def test_eigenvalue_figure_shows_the_eigenvalues(gait, preset, tmp_path, monkeypatch):
    """Every eigenvalue of the gait is drawn at (Re, Im) in the figure's axes."""
    saved = _drawn_figures(monkeypatch)
    F.plot_eigenvalues(gait.eigenvalues, tmp_path / "eig", dpi=40, formats=("png",),
                       reference=preset.max_abs_eigenvalue)
    assert saved
    pts = _plotted_points(saved[-1])
    for lam in gait.eigenvalues:
        d = np.min(np.hypot(pts[:, 0] - lam.real, pts[:, 1] - lam.imag))
        assert d < 1e-12, f"eigenvalue {lam} not drawn (nearest point {d:.3g} away)"
