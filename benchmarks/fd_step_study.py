"""Convergence study of the central-difference Jacobian's step size (run by hand).

    python benchmarks/fd_step_study.py [--quick]

For each integration tolerance and each difference step h, the error of
max|lambda| from central differences against the exact (variational) value at
the same tolerance.  Truncation error falls like h^2 until integration noise,
~tol/h, takes over; the basis of ``passivewalk.solvers.fixedpoint.DEFAULT_FD_STEP``.
"""

import argparse

import numpy as np

from passivewalk import Options, Walker, find_fixed_point, get_preset
from passivewalk.presentation.cli_format import format_table
from passivewalk.solvers.fixedpoint import fd_jacobian, sorted_eigenvalues

STEPS = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7)
TOLS = (1e-10, 1e-12)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="two steps at one tolerance (a smoke run for the tests)")
    args = ap.parse_args(argv)
    steps, tols = (STEPS[::4], TOLS[-1:]) if args.quick else (STEPS, TOLS)
    pre = get_preset("coleman2001")
    rows = []
    for tol in tols:
        walker = Walker(pre.params, Options(rtol=tol, atol=tol))
        fp = find_fixed_point(walker, np.array(pre.state))
        exact = fp.max_abs_eigenvalue
        for h in steps:
            J, _ = fd_jacobian(walker, fp.state, h=h)
            err = abs(float(np.abs(sorted_eigenvalues(J)[0])) - exact)
            rows.append([f"{tol:g}", f"{h:g}", f"{err:.2e}"])
    print(format_table(["tolerance", "step h", "|max|lambda|_fd - exact|"], rows))


if __name__ == "__main__":
    main()
