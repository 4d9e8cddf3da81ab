"""Cost of the linear robustness measures against one fixed-point solve (by hand, warm compile cache).

    PYTHONPATH=$PWD/src python benchmarks/robustness_linear.py [--repeats 30]

Times, interleaved in one run on the paper's gait, ``find_fixed_point`` from the
paper's printed q* (Newton with the exact Jacobian and the eigenvalues, as the
``gait`` test fixture solves it) and ``linear_robustness(J)`` (max|λ|, κ, G and
its n, ρ_1e-3 and ρ_1e-2), and the parts of the latter.  Prints the best and the
median of ``--repeats`` runs in milliseconds (the machine is shared: the best is
the least disturbed), their ratios to the fixed point (issue 21's target: the
deterministic measures ≤ 3× one fixed point), the load average, and then the
JSON object of all numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from passivewalk import Walker, find_fixed_point, get_preset
from passivewalk.analyses.robustness.linear import (eigenvalue_condition, linear_robustness,
                                                    pseudospectral_radius, transient_growth)


def _time(f) -> float:
    t = time.perf_counter()
    f()
    return (time.perf_counter() - t) * 1e3


def main(repeats: int) -> dict:
    preset = get_preset("coleman2001")
    walker = Walker(preset.params)
    x0 = np.array(preset.state)
    fp = find_fixed_point(walker, x0)          # compile / warm the cache
    J = fp.jacobian
    cases = {
        "fixed_point": lambda: find_fixed_point(walker, x0),
        "linear_robustness": lambda: linear_robustness(J),
        "transient_growth": lambda: transient_growth(J),
        "eigenvalue_condition": lambda: eigenvalue_condition(J),
        "rho_1e-3": lambda: pseudospectral_radius(J, 1e-3),
        "rho_1e-2": lambda: pseudospectral_radius(J, 1e-2),
    }
    for f in cases.values():
        f()
    times = {k: [] for k in cases}
    for _ in range(repeats):
        for k, f in cases.items():
            times[k].append(_time(f))
    best = {k: float(np.min(v)) for k, v in times.items()}
    median = {k: float(np.median(v)) for k, v in times.items()}
    r = linear_robustness(J)
    out = {"repeats": repeats, "newton_iterations": fp.iterations, "best_ms": best,
           "median_ms": median,
           "ratio_best": best["linear_robustness"] / best["fixed_point"],
           "ratio_median": median["linear_robustness"] / median["fixed_point"],
           "loadavg": os.getloadavg(), "cpus": os.cpu_count(),
           "measures": {"max_abs_eigenvalue": r.max_abs_eigenvalue, "kappa": r.kappa,
                        "growth": r.growth, "growth_n": r.growth_n,
                        "rho_1e-3": r.rho_1e_3, "rho_1e-2": r.rho_1e_2}}
    print(f"{'ms':22s} {'best':>8s} {'median':>8s}")
    for k in cases:
        print(f"{k:22s} {best[k]:8.3f} {median[k]:8.3f}")
    print(f"linear_robustness / fixed_point: best {out['ratio_best']:.2f}, "
          f"median {out['ratio_median']:.2f} (target <= 3)")
    print("load average (1, 5, 15 min): {:.2f} {:.2f} {:.2f} on {} cpus".format(
        *out["loadavg"], out["cpus"]))
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    print(json.dumps(main(ap.parse_args().repeats), indent=1))
