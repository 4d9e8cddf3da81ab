"""``passivewalk bench``: the compiled step map against the obvious scipy baseline, in one run.

Both paths integrate the same generated equations at rtol = atol = 1e-12 from
the paper's rounded q*: the baseline is scipy ``solve_ivp`` (DOP853) with the
equations as plain Python/numpy and scipy's event location
(:mod:`passivewalk.solvers.reference`); the compiled path is :class:`Walker`.  Times are
medians of warm calls on one core (numba kernels here are serial; BLAS is not
used in the hot path).  Accuracy: each path's P(q) against a much tighter run
(compiled at 1e-14).  Because the machine is shared and noisy, compare the
ratio, not absolute times, across runs.
"""

from __future__ import annotations

import logging
import sys
import time

import numpy as np

from passivewalk.presentation.cli_format import format_table
from passivewalk.solvers.fixedpoint import find_fixed_point
from passivewalk.model.parameters import get_preset
from passivewalk.solvers.reference import ReferenceWalker
from passivewalk.solvers.stepmap import Options, Walker, thread_count


def _median_ms(fn, n: int) -> float:
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


def _lambdify_baseline_ms(pre, x, tol, repeats):
    """scipy DOP853 on ``sympy.lambdify`` of M and F (no cse): the literal 'obvious way'."""
    from passivewalk.model.derivation import lambdified_eom
    f = lambdified_eom()
    p = tuple(pre.params.as_array())

    def rhs(t, y):
        M, F = f(y[:4], y[4:], p)
        return np.concatenate([y[4:], np.linalg.solve(np.asarray(M, float),
                                                       np.asarray(F, float).ravel())])
    ref = ReferenceWalker(pre.params, rtol=tol, atol=tol)
    ref.rhs = rhs
    out = ref.step(x)
    return _median_ms(lambda: ref.step(x), repeats), out


def map_rate(n_cols: int = 3, n_rows: int = 31) -> dict:
    """Grid points per second of CPU on one core through the column jobs' own path.

    A small alpha x W map around the paper's gait (alpha 0.07-0.078, W 0.25-0.55),
    solved by :func:`passivewalk.study.fanout.solve_spine` and
    :func:`~passivewalk.study.fanout.solve_columns` on one thread: per point a
    continuation from its neighbour, the fixed point, its eigenvalues and located
    contact loads, and the dataset record.  The kernels must be compiled already
    (the caller warms them).  Process CPU time, so a busy machine slows it less.
    """
    from passivewalk.study.config import parse_study
    from passivewalk.study.fanout import solve_columns, solve_seed, solve_spine

    study = parse_study("bench", {"seed": {"preset": "coleman2001"}, "grid": [
        {"param": "alpha", "start": 0.07, "stop": 0.078, "count": n_cols},
        {"param": "W", "start": 0.25, "stop": 0.55, "count": n_rows}]}, {})
    seed = solve_seed(study)
    spine = solve_spine(study, seed, threads=1)
    t0 = time.process_time()
    rows = solve_columns(study, range(n_cols), spine, threads=1)
    cpu = time.process_time() - t0
    return {"map_points": len(rows), "map_gaits": sum(r["status"] == "ok" for r in rows),
            "map_cpu_s": cpu, "map_gaits_per_s": len(rows) / cpu,
            "map_ms_per_gait": 1e3 * cpu / len(rows)}


def run_bench(repeats: int = 30, progress: bool = True, tol: float = 1e-12,
              lambdify: bool = False) -> dict:
    """Run the benchmark and return its numbers (also printed as a table if ``progress``).

    ``lambdify``: also time the literal textbook baseline (sympy.lambdify without
    common-subexpression elimination; ~1 s per step map, so only 3 calls).
    """
    if repeats < 3:
        raise ValueError(f"repeats must be >= 3, got {repeats}")
    say = (lambda msg: print(msg, file=sys.stderr, flush=True)) if progress else (lambda msg: None)
    pre = get_preset("coleman2001")
    x = np.array(pre.state)
    walker = Walker(pre.params, Options(rtol=tol, atol=tol))
    ref = ReferenceWalker(pre.params, rtol=tol, atol=tol)
    tight = Walker(pre.params, Options(rtol=1e-14, atol=1e-14)).step(x)

    with thread_count(1):
        say("warming up (compiles on first use with an empty cache) ...")
        t0 = time.perf_counter()
        walker.step(x)
        walker.step_jacobian(x)
        warm_s = time.perf_counter() - t0
        r = walker.step(x)
        rb = ref.step(x)
        say(f"baseline: {repeats} scipy step maps ...")
        base_ms = _median_ms(lambda: ref.step(x), repeats)
        say(f"compiled: {10 * repeats} step maps ...")
        comp_ms = _median_ms(lambda: walker.step(x), 10 * repeats)
        jac_ms = _median_ms(lambda: walker.step_jacobian(x), 3 * repeats)
        say("fixed point with exact Jacobian and eigenvalues, from the rounded q* ...")
        fp_ms = _median_ms(lambda: find_fixed_point(walker, x), repeats)
        fp = find_fixed_point(walker, x)
        fd_ms = _median_ms(lambda: find_fixed_point(walker, x, jacobian="fd"), max(3, repeats // 3))
        say("a 3 x 31 map through the column jobs' path (continuation + metrics + records) ...")
        study_log = logging.getLogger("passivewalk.study")
        level = study_log.level
        study_log.setLevel(logging.WARNING)         # no line per grid point
        try:
            rate = map_rate()
        finally:
            study_log.setLevel(level)

    d = {
        "tolerance": tol,
        "baseline_step_ms": base_ms,
        "compiled_step_ms": comp_ms,
        "ratio": base_ms / comp_ms,
        "rhs_evals": r.nfev,
        "baseline_rhs_evals": int(rb["nfev"]),
        "jacobian_step_ms": jac_ms,
        "fixed_point_ms": fp_ms,
        "fixed_point_fd_ms": fd_ms,
        "max_abs_eigenvalue": fp.max_abs_eigenvalue,
        "compiled_error": float(np.max(np.abs(r.state - tight.state))),
        "baseline_error": float(np.max(np.abs(rb["state"] - tight.state))),
        "paths_difference": float(np.max(np.abs(r.state - rb["state"]))),
        "warmup_s": warm_s,
        **rate,
    }
    if lambdify:
        say("lambdify baseline: deriving the equations with sympy (~10 s) ...")
        lam_ms, lam_out = _lambdify_baseline_ms(pre, x, tol, 3)
        d["lambdify_baseline_step_ms"] = lam_ms
        d["lambdify_ratio"] = lam_ms / comp_ms
        d["lambdify_error"] = float(np.max(np.abs(lam_out["state"] - tight.state)))
    if progress:
        rows = [
            ["scipy baseline step map", f"{base_ms:.2f} ms", f"{d['baseline_rhs_evals']}",
             f"{d['baseline_error']:.1e}"],
            ["compiled step map", f"{comp_ms:.4f} ms", f"{d['rhs_evals']}",
             f"{d['compiled_error']:.1e}"],
            ["ratio baseline/compiled", f"{d['ratio']:.0f}x", "", ""],
        ]
        if lambdify:
            rows += [["scipy + sympy.lambdify (no cse)", f"{d['lambdify_baseline_step_ms']:.0f} ms",
                      "", f"{d['lambdify_error']:.1e}"],
                     ["ratio lambdify/compiled", f"{d['lambdify_ratio']:.0f}x", "", ""]]
        rows += [
            ["step map + exact Jacobian", f"{jac_ms:.3f} ms", "", ""],
            ["fixed point, exact Jacobian", f"{fp_ms:.2f} ms", "", ""],
            ["fixed point, central differences", f"{fd_ms:.2f} ms", "", ""],
            [f"map ({rate['map_points']} points, per gait)", f"{rate['map_ms_per_gait']:.2f} ms",
             "", f"{rate['map_gaits_per_s']:.0f} gaits/s/core"],
        ]
        print(format_table(["what (rtol=atol=%g, 1 core, median)" % tol, "time", "RHS evals",
                            "error vs 1e-14"], rows))
    return d
