"""Accuracy of the central-difference parameter derivative P_p used by the branch
corrector (solvers/branchcore.py, step h = 1e-5 max(1, |p|)), at the paper's gait.

    PYTHONPATH=src python benchmarks/branch_param_derivative.py

Reference: Richardson extrapolation of the h = 1e-3 and 1e-4 central differences
(truncation O(h^4)); printed: max-norm error relative to max|P_p|.
"""

from __future__ import annotations

import warnings

import numpy as np

from passivewalk import Walker, find_fixed_point, get_preset
from passivewalk.model.parameters import ParameterWarning


def main() -> None:
    warnings.simplefilter("ignore", ParameterWarning)
    pre = get_preset("coleman2001")
    x = find_fixed_point(Walker(pre.params), np.array(pre.state)).state
    steps = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
    print("param  max|P_p|  " + "  ".join(f"h={h:g}".rjust(10) for h in steps))
    for name in ("alpha", "W", "R1", "Zcm"):
        p0 = getattr(pre.params, name)

        def P(v, name=name):
            return Walker(pre.params.replace(**{name: v})).step(x, ground_tol=np.inf).state

        d = {h: (P(p0 + h) - P(p0 - h)) / (2 * h) for h in steps}
        ref = (100 * d[1e-4] - d[1e-3]) / 99
        scale = np.max(np.abs(ref))
        errs = [np.max(np.abs(d[h] - ref)) / scale for h in steps]
        print(f"{name:5s}  {scale:8.3g}  " + "  ".join(f"{e:10.2e}" for e in errs))


if __name__ == "__main__":
    main()
