"""Benchmark: a 100-point boundary curve of the walker, one core.

    PYTHONPATH=src NUMBA_NUM_THREADS=1 python benchmarks/bench_boundary.py

The Neimark-Sacker point below the paper's W (located on the W branch) followed
over alpha = 0.0702 ... 0.0902 in 100 values (budget, issue 10: <= 30 s).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from passivewalk.analyses.branches import walker_branch, walker_problem
from passivewalk.model.parameters import ParameterWarning, get_preset
from passivewalk.solvers.boundary import follow_boundary
from passivewalk.solvers.branch import BranchSettings
from passivewalk.solvers.stepmap import Options


def main() -> None:
    warnings.simplefilter("ignore", ParameterWarning)
    pre = get_preset("coleman2001")
    res = walker_branch("W", settings=BranchSettings(target=0.3, directions=(-1,),
                                                     follow_period_doubling=False))
    ns = [e for e in res.events if e["type"] == "neimark_sacker"][0]
    opts = Options(allow_scuff=True)
    qs = np.linspace(pre.params.alpha, pre.params.alpha + 0.02, 100)
    t = time.perf_counter()
    cur = follow_boundary(lambda a: walker_problem(pre.params.replace(alpha=a), "W", opts),
                          "neimark_sacker", ns, qs, q_name="alpha")
    secs = time.perf_counter() - t
    print(f"Neimark-Sacker curve in (alpha, W): {len(cur.points)} points, status {cur.status} "
          f"({cur.reason}); {secs:.2f} s (budget 30 s)")
    for p in cur.points[::33] + cur.points[-1:]:
        print(f"  alpha={p['q']:.6f}  W={p['value']:.12f}  angle={p['angle']:.9f}")


if __name__ == "__main__":
    main()
