"""The gait-optimisation targets of issue 11, run through the CLI and timed.

Target 1: the 12 parameters other than R2 free (R2 = 0), boxes alpha in
[0.002, 0.0702], R1 in [0, 0.6], W in [0.02, 1], Xcm in [-0.5, 0.5], Ycm in
[-1.5, 1.5], Zcm in [0, 1], tensor components in [-1, 1]; clearance >= 0.0028;
from the paper's gait; goal max|lambda| <= 0.66 within 10 minutes.
Target 2: the same with alpha in [0.002, 0.3] and clearance >= 1e-4; goal
max|lambda| <= 0.45 within 10 minutes.

Usage (from the repository root; 2 cores):

    PYTHONPATH=$PWD/src python benchmarks/optimize_targets.py [--budget-s 600] [--seed 0]
        [--only 1|2] [--out results/optimize_targets.json]

Prints one table row and one JSON object per target (with the exact command,
the wall time, the load average before and after, the verified optimum).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

FREE = "alpha,W,R1,Xcm,Ycm,Zcm,Ixx,Iyy,Izz,Ixy,Ixz,Iyz"
COMMON_BOUNDS = ["R1=0:0.6", "W=0.02:1", "Xcm=-0.5:0.5", "Ycm=-1.5:1.5", "Zcm=0:1",
                 *(f"{n}=-1:1" for n in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"))]
TARGETS = {
    1: {"alpha": "0.002:0.0702", "min_clearance": "0.0028", "goal": 0.66},
    2: {"alpha": "0.002:0.3", "min_clearance": "1e-4", "goal": 0.45},
}


def command(target: int, budget_s: float, seed: int, history: str | None) -> list[str]:
    t = TARGETS[target]
    cmd = [sys.executable, "-m", "passivewalk", "optimize", "--free", FREE,
           "--set", "R2=0"]
    for b in [f"alpha={t['alpha']}", *COMMON_BOUNDS]:
        cmd += ["--bound", b]
    cmd += ["--min-clearance", t["min_clearance"], "--seed", str(seed),
            "--budget-s", str(budget_s), "--starts", "2", "--jobs", "2", "--json"]
    if history:
        cmd += ["--history", history]
    return cmd


def run(target: int, budget_s: float, seed: int, history: str | None) -> dict:
    cmd = command(target, budget_s, seed, history)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    try:
        d = json.loads(proc.stdout)
    except json.JSONDecodeError:
        d = {"status": "failed", "reason": proc.stderr.strip().splitlines()[-1:]}
    goal = TARGETS[target]["goal"]
    m = d.get("max_abs_eigenvalue")
    return {
        "target": target, "goal": goal, "max_abs_eigenvalue": m,
        "reached": bool(m is not None and m <= goal and d.get("verified")),
        "verified": d.get("verified"), "fd_max_abs_eigenvalue": d.get("fd_max_abs_eigenvalue"),
        "fd_max_abs_eigenvalue_h1e_6": d.get("fd_max_abs_eigenvalue_h1e_6"),
        "eigenvalue_condition": d.get("eigenvalue_condition"),
        "lower_bound": d.get("lower_bound"), "start_max_abs_eigenvalue":
            d.get("start_max_abs_eigenvalue"), "start_lower_bound": d.get("start_lower_bound"),
        "evaluations": d.get("evaluations"), "wall_s": round(wall, 1),
        "load_before": [round(v, 2) for v in load0], "load_after": [round(v, 2) for v in load1],
        "constraints": d.get("constraints"), "params": d.get("params"),
        "stop_reasons": d.get("stop_reasons"), "exit": proc.returncode,
        "command": " ".join(cmd[1:]),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-s", type=float, default=600.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", type=int, choices=(1, 2))
    ap.add_argument("--out", help="write the JSON list here too")
    ap.add_argument("--history-dir", help="write each target's evaluation history here")
    a = ap.parse_args()
    rows = []
    for target in ([a.only] if a.only else [1, 2]):
        hist = (os.path.join(a.history_dir, f"target{target}.parquet")
                if a.history_dir else None)
        r = run(target, a.budget_s, a.seed, hist)
        rows.append(r)
        print(json.dumps(r), flush=True)
    print(f"{'target':6s} {'goal':>5s} {'max|lambda|':>12s} {'bound':>8s} {'evals':>7s} "
          f"{'wall s':>7s} {'load 1-min before/after':>24s} reached")
    for r in rows:
        m = r["max_abs_eigenvalue"]
        lb = r["lower_bound"]
        print(f"{r['target']:6d} {r['goal']:5.2f} {m if m is None else f'{m:.5f}':>12} "
              f"{lb if lb is None else f'{lb:.5f}':>8} {r['evaluations'] or 0:7d} "
              f"{r['wall_s']:7.1f} {r['load_before'][0]:11.2f}/{r['load_after'][0]:<11.2f} "
              f"{r['reached']}")
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
