"""CLI paths and tools beyond the JSON contracts of test_cli.py: every subcommand's
documented options, text output, --version, the generator's --check, the compile
cache's content hash and the benchmark scripts (tiny arguments).

Commands run in-process (``main``) where possible; one subprocess per script.
"""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from passivewalk import __version__
from passivewalk.infra import cache as _cache
from passivewalk.cli import main
from conftest import ROOT



def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_version_in_process_and_as_module(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"passivewalk {__version__}"
    r = subprocess.run([sys.executable, "-m", "passivewalk", "--version"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == f"passivewalk {__version__}"


def test_reproduce_json_rows_match_the_gait(capsys, gait, preset):
    assert main(["reproduce", "--json"]) == 0
    rows = _json(capsys)
    by = {r["quantity"]: r for r in rows}
    assert len(rows) == 10 and all(r["ok"] for r in rows)
    assert by["max_abs_eigenvalue"]["ours"] == pytest.approx(gait.max_abs_eigenvalue, abs=1e-12)
    assert by["max_abs_eigenvalue"]["paper"] == preset.max_abs_eigenvalue
    assert by["period"]["ours"] == pytest.approx(gait.period, abs=1e-12)
    for r in rows:
        assert r["difference"] == pytest.approx(r["ours"] - r["paper"], abs=1e-15)
        assert abs(r["difference"]) <= r["bound"]
    ours_states = [r["ours"] for r in rows[:8]]
    np.testing.assert_allclose(ours_states, gait.state, atol=1e-12)


def test_fixed_point_fd_jacobian_and_fd_step(capsys, gait):
    """--jacobian fd gives the exact Jacobian's eigenvalues to FD accuracy, and --fd-step
    is honoured: a coarse step is measurably worse (truncation error ~h^2)."""
    errs = {}
    for h in ("1e-5", "3e-3"):
        assert main(["fixed-point", "--jacobian", "fd", "--fd-step", h, "--json"]) == 0
        d = _json(capsys)
        assert d["status"] == "ok" and d["jacobian_method"] == "fd"
        errs[h] = abs(d["max_abs_eigenvalue"] - gait.max_abs_eigenvalue)
    assert errs["1e-5"] < 1e-6
    assert errs["3e-3"] > 10 * errs["1e-5"]


def test_fixed_point_and_step_text_output_match_json(capsys):
    assert main(["fixed-point", "--json"]) == 0
    d = _json(capsys)
    assert main(["fixed-point"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("status: ok")
    m = re.search(r"max\|lambda\| (\S+)", text)
    assert float(m.group(1)) == pytest.approx(d["max_abs_eigenvalue"], abs=1e-10)
    for name, v in zip(("phi", "psi", "theta_st", "theta_sw"), d["state"]):
        m = re.search(rf"^  {name}\s+(\S+)$", text, re.M)
        assert float(m.group(1)) == pytest.approx(v, abs=1e-10), name
    mods = [float(x) for x in re.findall(r"\|(\d\.\d+)\|", text)]
    assert mods == pytest.approx([np.hypot(*z) for z in d["eigenvalues"]], abs=1e-10)

    assert main(["step", "--json"]) == 0
    s = _json(capsys)
    assert main(["step"]) == 0
    text = capsys.readouterr().out
    assert float(re.search(r"period (\S+)", text).group(1)) == pytest.approx(s["period"],
                                                                            abs=1e-10)
    assert float(re.search(r"min clearance (\S+)", text).group(1)) == \
        pytest.approx(s["min_clearance"], rel=1e-5)
    assert int(re.search(r"RHS evaluations (\d+)", text).group(1)) == s["nfev"]


def test_plot_gait_from_state_with_animation(tmp_path, capsys, preset):
    from PIL import Image
    state = ",".join(str(v) for v in preset.state)
    gif = tmp_path / "walk.gif"
    assert main(["plot-gait", "--state", state, "--steps", "1", "--out", str(tmp_path / "g"),
                 "--format", "png", "--animation", str(gif), "--animation-steps", "1",
                 "--fps", "4", "--json"]) == 0
    d = _json(capsys)
    assert d["steps"] == ["ok"] and str(gif) in d["files"]
    # --state: no gait solved, so no eigenvalue figure
    assert not any("eigenvalues" in f for f in d["files"])
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with Image.open(gif) as im:
        n = getattr(im, "n_frames", 1)
        frames = []
        for k in (0, n - 1):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=float))
    assert n >= 3                               # one step at 4 fps, ~1 time unit
    assert np.abs(frames[0] - frames[1]).mean() > 0.1      # the walker moved
    assert frames[0].std() > 1.0                            # not blank


def test_basin_slice_ranges_and_options(tmp_path, capsys):
    out = tmp_path / "b"
    assert main(["basin-slice", "--a", "theta_st", "--range-a=-0.01,0.02", "--n-a", "2",
                 "--b", "dtheta_st", "--range-b=-0.03, 0.04", "--n-b", "3", "--steps", "25",
                 "--conv-tol", "1e-3", "--threads", "1", "--out", str(out), "--format", "png",
                 "--quiet", "--json"]) == 0
    d = _json(capsys)
    assert d["conv_tol"] == 1e-3 and d["n_steps"] == 25 and d["n_cells"] == 6
    t = pd.read_csv(f"{out}.csv")
    assert set(t["coord_a"]) == {"theta_st"} and set(t["coord_b"]) == {"dtheta_st"}
    assert sorted(set(t["delta_a"])) == pytest.approx([-0.01, 0.02], abs=1e-15)
    assert sorted(set(t["delta_b"])) == pytest.approx([-0.03, 0.005, 0.04], abs=1e-15)
    assert t["steps"].max() <= 25
    # text output: the summary line agrees with the table
    assert main(["basin-slice", "--n-a", "2", "--n-b", "2", "--steps", "10", "--out",
                 str(tmp_path / "c"), "--format", "png", "--quiet"]) == 0
    text = capsys.readouterr().out
    t2 = pd.read_csv(tmp_path / "c.csv")
    m = re.search(r"psi x dpsi: (\d+)/(\d+) cells converge", text)
    assert (int(m.group(1)), int(m.group(2))) == ((t2["outcome"] == "converged").sum(), 4)
    assert main(["basin-slice", "--range-a", "0.1", "--quiet"]) == 2
    assert "--range-a: expected LO,HI" in capsys.readouterr().err


def test_bench_quick_run(capsys):
    assert main(["bench", "--repeats", "3", "--json"]) == 0
    d = _json(capsys)
    assert d["compiled_step_ms"] > 0 and d["baseline_step_ms"] > 0
    assert d["ratio"] == pytest.approx(d["baseline_step_ms"] / d["compiled_step_ms"])
    assert d["paths_difference"] < 1e-9 and d["compiled_error"] < 1e-9
    assert d["max_abs_eigenvalue"] == pytest.approx(0.8391560, abs=1e-6)
    # the small map: every point solved, and the rate is points per CPU second
    assert d["map_points"] == 93 and d["map_gaits"] == 93
    assert d["map_gaits_per_s"] == pytest.approx(d["map_points"] / d["map_cpu_s"])
    assert main(["bench", "--repeats", "2"]) == 2
    assert "--repeats must be >= 3" in capsys.readouterr().err


def test_derive_equations_check(tmp_path, monkeypatch):
    """--check exits 0 when the file is what the generator writes and 1 otherwise (the
    derivation itself is replaced by the committed text: test_generated regenerates it)."""
    from passivewalk.model import derivation
    committed = (ROOT / "src" / "passivewalk" / "model" / "_generated.py").read_text()
    monkeypatch.setattr(derivation, "generate", lambda: committed)
    same = tmp_path / "same.py"
    same.write_text(committed)
    stale = tmp_path / "stale.py"
    stale.write_text(committed.replace("cos(", "sin(", 1))
    assert derivation.main(["--check", "--output", str(same)]) == 0
    assert derivation.main(["--check", "--output", str(stale)]) == 1
    assert derivation.main(["--check", "--output", str(tmp_path / "missing.py")]) == 1
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "derive_equations.py"), "--help"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "--check" in r.stdout


def test_compile_cache_hash_follows_kernel_sources(tmp_path, monkeypatch):
    """The cache directory's hash changes when a module with kernels (or the generated
    equations) changes, and not when a module without kernels does."""
    pkg = tmp_path / "passivewalk"
    shutil.copytree(Path(_cache.__file__).parents[1], pkg,
                    ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(_cache, "_PKG", pkg)
    h0 = _cache.source_hash()
    assert h0 == _cache.source_hash()
    plain = pkg / "analyses" / "reproduce.py"
    assert b"jit" not in plain.read_bytes()
    plain.write_text(plain.read_text() + "\n# an edit without kernels\n")
    assert _cache.source_hash() == h0
    for kernel in ("model/dynamics.py", "model/_generated.py", "solvers/integrator.py",
                   "solvers/_dop853.py"):
        f = pkg / kernel
        old = f.read_text()
        f.write_text(old + "\n# an edit\n")
        assert _cache.source_hash() != h0, kernel
        f.write_text(old)
        assert _cache.source_hash() == h0, kernel
    monkeypatch.setenv("PASSIVEWALK_CACHE_DIR", str(tmp_path / "c"))
    assert _cache.cache_dir() == tmp_path / "c" / f"numba-{h0}"
    import numba
    # numba's optimisation level is part of the hash (machine code differs by level)
    monkeypatch.setattr(numba.config, "OPT", 3 if int(numba.config.OPT) != 3 else 1)
    assert _cache.source_hash() != h0


def test_numba_opt_default_is_set_unless_the_user_chose(tmp_path):
    """A fresh interpreter importing passivewalk gets NUMBA_OPT = DEFAULT_OPT; a user's
    NUMBA_OPT is kept."""
    code = "import passivewalk, numba, os; print(int(numba.config.OPT), os.environ['NUMBA_OPT'])"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_OPT"}
    env["PYTHONPATH"] = str(ROOT / "src")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=120, check=True)
    assert r.stdout.split() == [str(_cache.DEFAULT_OPT)] * 2
    env["NUMBA_OPT"] = "2"
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=120, check=True)
    assert r.stdout.split() == ["2", "2"]


@pytest.mark.slow
@pytest.mark.parametrize("script, args, words", [
    ("bench_stepmap.py", ["--repeats", "3"], '"ratio"'),
    ("fd_step_study.py", ["--quick"], "step h"),
])
def test_benchmark_scripts_run(script, args, words):
    import os
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args],
                       capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-1500:]
    assert words in r.stdout


def test_mutants_harness_lists_and_checks_patterns():
    """The mutation harness (benchmarks/mutants.py, a benchmark run by hand): at least 12
    mutants, and every pattern applies exactly as often as stated to today's sources."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import mutants
    finally:
        sys.path.pop(0)
    assert len(mutants.MUTANTS) >= 12
    for m in mutants.MUTANTS:
        for rel, old, _new, count in m.patches:
            mutants.locate(m, ROOT, rel, old, count)        # raises PatternError if not
