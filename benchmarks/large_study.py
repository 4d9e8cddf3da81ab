"""Throughput of a large grid study through the workflow: wall time against the gaits' CPU time.

    python benchmarks/large_study.py [--count 101] [--cores 2] [--column-jobs N] [--keep DIR]

Writes a config with one study, an alpha x W grid of ``count`` x ``count``
gaits around the paper's (alpha 0.02-0.10, W 0.25-0.65, as the default
study's alpha_W map), ``figures: false`` and nothing else, into a new
working directory; fills the compile cache first (the ``warm_cache`` rule in a
scratch directory, not timed: a first start is measured by
``benchmarks/cold_start.py``), then times ``snakemake --cores N`` -- every job
of the study, ``warm_cache`` (now loading the kernels) included -- and reports,
from that one run:

* ``wall_s`` -- the timed Snakemake run, start to finish;
* ``gait_cpu_s`` -- the sum of the dataset's ``seconds`` column (each grid
  point's own solve time, continuation + metrics; spine points included);
* ``process_cpu_s`` -- user + system CPU of Snakemake and every job process;
* ``ratio`` = wall_s / (gait_cpu_s / cores): 1 would be a perfect fan-out with
  no start-up cost; ``process_ratio`` the same with process_cpu_s;
* ``gaits_per_s`` -- grid points per second of wall time, and per core;
* ``timeline`` -- each job's first and last log line, in seconds from the
  start of the timed run (where the wall time goes: Snakemake's own start
  before the first job, the serial spine and aggregate, the waves of column jobs).

Prints a table and, with ``--json``, a JSON object.  The machine is shared and
noisy: compare ratios, and repeat.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import pyarrow.parquet as pq
import yaml

ROOT = Path(__file__).resolve().parents[1]


def _config(count: int, column_jobs: int | None) -> dict:
    study = {"description": f"{count} x {count} slope x hip width (benchmark)",
             "seed": {"preset": "coleman2001"},
             "grid": [{"param": "alpha", "start": 0.02, "stop": 0.10, "count": count},
                      {"param": "W", "start": 0.25, "stop": 0.65, "count": count}]}
    if column_jobs:
        study["column_jobs"] = column_jobs
    return {"studies": {"map": study}, "figures": False}


def _snakemake(workdir: Path, cores: int, *targets: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(workdir), "--cores", str(cores), *targets]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=3600)


def run(count: int, cores: int, column_jobs: int | None, workdir: Path) -> dict:
    for d in (workdir, workdir / "warm-up"):
        (d / "config").mkdir(parents=True, exist_ok=True)
        (d / "config" / "config.yaml").write_text(yaml.safe_dump(_config(count, column_jobs)))
    # Compile (if the cache is cold) in a scratch directory: the timed run then
    # runs every job, warm_cache included, with the kernels already on disk.
    r = _snakemake(workdir / "warm-up", cores, "results/warm-cache.json")
    if r.returncode:
        raise SystemExit(f"warm-up failed:\n{r.stderr[-3000:]}")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0, epoch0 = time.perf_counter(), time.time()
    r = _snakemake(workdir, cores)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode:
        raise SystemExit(f"study failed:\n{r.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    table = pq.read_table(workdir / "results" / "studies" / "map.parquet",
                          columns=["status", "seconds"]).to_pydict()
    spine = pq.read_table(workdir / "results" / "work" / "map" / "spine.parquet",
                          columns=["seconds"]).to_pydict()
    gait_cpu = sum(s or 0.0 for s in table["seconds"]) + sum(s or 0.0 for s in spine["seconds"])
    n = len(table["status"])
    n_jobs = len(list((workdir / "results" / "dataset" / "study=map").glob("part-*.parquet")))
    return {"grid": f"{count} x {count}", "points": n,
            "gaits": sum(s == "ok" for s in table["status"]), "cores": cores,
            "column_jobs": n_jobs, "wall_s": round(wall, 2), "gait_cpu_s": round(gait_cpu, 2),
            "process_cpu_s": round(cpu, 2), "ratio": round(wall / (gait_cpu / cores), 3),
            "process_ratio": round(wall / (cpu / cores), 3),
            "gaits_per_s": round(n / wall, 1), "gaits_per_s_per_core": round(n / wall / cores, 1),
            "ms_per_gait_cpu": round(1e3 * gait_cpu / n, 3),
            "load_average": [round(x, 2) for x in os.getloadavg()],
            "timeline": _timeline(workdir / "logs", epoch0)}


def _timeline(logs: Path, epoch0: float) -> dict[str, list[float]]:
    """{job log name: [first, last log line]} in seconds after ``epoch0``, by start."""
    out = {}
    for f in sorted(logs.rglob("*.log")):
        stamps = [datetime.strptime(line[:23], "%Y-%m-%d %H:%M:%S,%f").timestamp()
                  for line in f.read_text().splitlines() if line[:2] == "20"]
        if stamps:
            out[f.stem] = [round(stamps[0] - epoch0, 2), round(stamps[-1] - epoch0, 2)]
    return dict(sorted(out.items(), key=lambda kv: kv[1]))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=101, help="grid points per axis (101)")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--column-jobs", type=int, default=None,
                    help="the study's column_jobs (default: the workflow's default)")
    ap.add_argument("--keep", type=Path, default=None, help="working directory to keep")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    if a.keep:
        out = run(a.count, a.cores, a.column_jobs, a.keep.resolve())
    else:
        with tempfile.TemporaryDirectory(prefix="pw-large-") as d:
            out = run(a.count, a.cores, a.column_jobs, Path(d))
    if a.json:
        print(json.dumps(out, indent=1))
    else:
        for k, v in out.items():
            print(f"{k:22s} {v}")


if __name__ == "__main__":
    main()
