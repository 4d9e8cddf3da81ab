"""Shared helpers and fixtures of the test suite.

Plain helpers (``from conftest import ROOT, run_snakemake``; pyproject puts tests/ on
the path): the repository root, the CI study's config (.test/config/config.yaml) and
expected results, one way to build a Snakemake command and run it, one way to make a
run directory.  Session fixtures, each computed once: the paper's preset, a walker and
its converged gait; the CI study's 'tiny' grid computed in-process (``tiny_grid``); the
CI study run by Snakemake (``ci_run``), which the workflow, job-order and SLURM tests
compare against.
"""

from __future__ import annotations

import copy
import fcntl
import json
import os
import shutil
import subprocess
import sys
import time
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import yaml

from passivewalk import Walker, find_fixed_point, get_preset

#: The repository root (the Snakefile, .test/, docs/, src/).
ROOT = Path(__file__).resolve().parents[1]
#: The CI study: tiny, finishes in seconds; its results are in EXPECTED.
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
EXPECTED = ROOT / ".test" / "expected"


@lru_cache(maxsize=1)
def _ci_config() -> dict:
    return yaml.safe_load(TEST_CONFIG.read_text())


def ci_config() -> dict:
    """The CI study's config as a dict (a fresh copy: edit it freely)."""
    return copy.deepcopy(_ci_config())


@lru_cache(maxsize=1)
def _schema_validator():
    from jsonschema import Draft202012Validator

    from passivewalk.study.schema import schema
    return Draft202012Validator(schema())


def check_workflow_config(cfg: dict) -> None:
    """The workflow's checks of a config, in-process: the schema, as the Snakefile
    validates it (nothing filled in), then the plan (workflow/rules/common.smk).
    Raises jsonschema's ``ValidationError`` or ``StudyConfigError`` naming the problem."""
    from passivewalk.study.plan import load_plan
    _schema_validator().validate(cfg)
    load_plan(cfg)


def snakemake_cmd(workdir: Path, *args: str) -> list[str]:
    """The command line of Snakemake on this repository's Snakefile in ``workdir``."""
    return [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
            "--directory", str(workdir), *args]


def run_snakemake(workdir: Path, *args: str, timeout: float = 600,
                  env: dict | None = None) -> subprocess.CompletedProcess:
    """Snakemake run to completion in ``workdir`` (output captured as text); ``timeout``
    in seconds."""
    return subprocess.run(snakemake_cmd(workdir, *args), capture_output=True, text=True,
                          timeout=timeout, env=env)


def make_workdir(parent: Path, config: Path | dict = TEST_CONFIG) -> Path:
    """``parent`` as a Snakemake run directory: config/config.yaml copied from a file
    or written from a dict (the CI study by default).  Returns the resolved path."""
    (parent / "config").mkdir(parents=True, exist_ok=True)
    target = parent / "config" / "config.yaml"
    if isinstance(config, dict):
        target.write_text(yaml.safe_dump(config))
    else:
        shutil.copy(config, target)
    return parent.resolve()


def copy_run(src: Path, dst: Path) -> Path:
    """A copy of a finished run directory that Snakemake sees as up to date (file
    times and .snakemake/ kept); returns ``dst``."""
    shutil.copytree(src, dst, symlinks=True)
    return dst


@pytest.fixture(scope="session")
def preset():
    return get_preset("coleman2001")


@pytest.fixture(scope="session")
def p(preset):
    return preset.params.as_array()


@pytest.fixture(scope="session")
def walker(preset):
    return Walker(preset.params)


@pytest.fixture(scope="session")
def gait(walker, preset):
    fp = find_fixed_point(walker, np.array(preset.state))
    assert fp.success, fp.reason
    return fp


def once_per_run(tmp_path_factory, name: str, build):
    """``build(directory)`` run once for the whole test run, every xdist worker included:
    the first worker to ask builds it under a lock in the temporary directory the
    workers share; the others wait for it and read its (JSON) result.  A build that
    failed leaves no result, and the next one to ask tries again."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent                       # shared by the workers of this run
    d, done = base / name, base / f"{name}.json"
    with open(base / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)         # released when the file closes
        if done.is_file():
            return json.loads(done.read_text())
        shutil.rmtree(d, ignore_errors=True)
        d.mkdir()
        value = build(d)
        done.write_text(json.dumps(value))
        return value


def _build_tiny_grid(d: Path) -> list:
    from passivewalk.jobs import grid as JG
    from passivewalk.study.plan import load_studies
    study = load_studies(ci_config())["tiny"]
    spec = study.to_dict()
    JG.run_seed(spec, str(d / "seed.parquet"))
    JG.run_spine(spec, str(d / "spine.parquet"))
    parts = []
    for k in range(study.n_jobs):
        out = d / "dataset" / f"study=tiny/part-{k}.parquet"
        JG.run_column(spec, study.job_columns(k), str(d / "spine.parquet"), str(out))
        parts.append(str(out))
    agg = d / "tiny.parquet"
    JG.run_aggregate(spec, parts, str(agg))
    return [spec, parts, str(agg)]


@pytest.fixture(scope="session")
def tiny_grid(tmp_path_factory):
    """The CI study's 'tiny' grid computed in-process by the grid jobs (seed, spine,
    each column job, aggregate), once per test run: (study spec dict, part paths,
    aggregate path).  Read it only; copy it to change it."""
    spec, parts, agg = once_per_run(tmp_path_factory, "tiny_grid", _build_tiny_grid)
    return spec, [Path(q) for q in parts], Path(agg)


def _build_ci_run(d: Path) -> str:
    d = make_workdir(d)
    t0 = time.perf_counter()
    r = run_snakemake(d, "--cores", "2", "--set-threads", "column=2", "spine=2")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    print(f"CI study (--cores 2): {time.perf_counter() - t0:.1f} s")
    return str(d)


@pytest.fixture(scope="session")
def ci_run(tmp_path_factory):
    """The CI study run by Snakemake from scratch (``--cores 2``, two threads per
    spine/column job), once per test run: its run directory.  Tests read it; a test
    that changes files works on a :func:`copy_run` of it."""
    return Path(once_per_run(tmp_path_factory, "ci_run", _build_ci_run))


#: property-based cases run, by test family (filled by the hypothesis tests; with
#: pytest-xdist each worker counts its own and sends them to the controller)
CASES: dict[str, int] = {}

#: xdist groups (each group's tests run on one worker, in order): the tests that read
#: the CI study's run or the tiny grid (built once per run: :func:`once_per_run`), and
#: the SLURM module (one cluster, its tests in order).  The SLURM run mostly waits for
#: the cluster, so it overlaps the other group's work on another worker.
_SHARED_RUN = ("ci_run", "tiny_grid")


def count_case(name: str) -> None:
    CASES[name] = CASES.get(name, 0) + 1


def _group(item) -> str | None:
    if item.path.name == "test_slurm.py":
        return "slurm"
    if any(f in item.fixturenames for f in _SHARED_RUN):
        return "ci_run"
    return None


def pytest_collection_modifyitems(config, items):
    """Mark the groups, and run them first (the SLURM module, the longest chain and
    mostly waiting, then the shared runs; each keeps its order): xdist hands work out
    in collection order, so they start at once and the rest fills in around them."""
    rank = {"slurm": 0, "ci_run": 1, None: 2}
    for item in items:
        g = _group(item)
        if g:
            item.add_marker(pytest.mark.xdist_group(g))
    items.sort(key=lambda item: rank[_group(item)])


def pytest_sessionfinish(session, exitstatus):
    out = getattr(session.config, "workeroutput", None)
    if out is not None:                      # an xdist worker: report to the controller
        out["cases"] = dict(CASES)


class _WorkerCases:
    """The controller's side: add each worker's counts (an xdist hook, so registered
    only where xdist is loaded)."""

    def pytest_testnodedown(self, node, error):
        for k, v in getattr(node, "workeroutput", {}).get("cases", {}).items():
            CASES[k] = CASES.get(k, 0) + v


def pytest_sessionstart(session):
    """With xdist workers, fill the compile cache once before they start
    (``passivewalk warm``: the kernel groups in two processes; on a filled cache a
    probe that compiles nothing), so that the workers do not each compile the same
    kernels.  A failed warm-up only costs time: every test compiles what it needs."""
    if os.environ.get("PYTEST_XDIST_WORKER") or not getattr(session.config.option,
                                                               "numprocesses", None):
        return
    subprocess.run([sys.executable, "-m", "passivewalk", "warm"], capture_output=True,
                   timeout=600, check=False)


def pytest_configure(config):
    if config.pluginmanager.hasplugin("xdist"):
        config.pluginmanager.register(_WorkerCases(), "passivewalk-worker-cases")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    cases = CASES
    if cases:
        total = sum(cases.values())
        parts = ", ".join(f"{k}: {v}" for k, v in cases.items())
        terminalreporter.write_line(f"property-based cases run: {total} ({parts})")
