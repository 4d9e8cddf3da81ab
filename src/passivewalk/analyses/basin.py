"""Basins of attraction of a gait: perturbations on the Poincare section, slices, rays.

The step map P acts on post-heelstrike states, which lie on the Poincare
section  h_sw(q) = 0  (swing foot on the ground) with  dh_sw/dt > 0  (moving
up).  A perturbation of a fixed point q* changes some of the 7 *free*
coordinates (every state component but one configuration coordinate,
``solve_for``, by default theta_sw) and is put back on the section by
:func:`project_to_section`, which solves h_sw = 0 for ``solve_for``.

Outcomes (``OUTCOMES``) of a perturbed state iterated up to ``n_steps`` steps:

``converged``
    after some step, max_i |x_i - q*_i| < conv_tol (``steps``: steps taken).
``fell``
    a step failed (``status``: the step map's status -- fell, scuff,
    no_heelstrike, stance_liftoff, no_separation, tensile_impulse, ... --
    ``reason``: the step map's words; ``steps``: steps completed before it).
``walking``
    neither within ``n_steps`` steps (``final_dist``: its last distance).
``invalid``
    the perturbation cannot be put on the section (no root of h_sw = 0 on the
    gait's branch, swing foot not moving up, stance foot with no compressive
    normal force, |psi| >= pi/2, non-finite dynamics); ``reason`` says which.

Everything here is a pure function returning frozen dataclasses holding pandas
DataFrames; no files are written.  Each row (grid cell, ray sample) is
iterated independently by the compiled ``iterate_batch`` kernel, so results do
not depend on the thread count or on the chunking used for progress reports.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pandas as pd

from passivewalk.model.dynamics import foot_height, foot_height_gradient, foot_height_rate, normal_force, rhs
from passivewalk.model.names import STATE_NAMES
from passivewalk.model.parameters import Parameters
from passivewalk.solvers.stepmap import (STATUS_NAMES, Options, Walker, default_threads, iterate_batch,
                      thread_count)
from passivewalk.solvers import integrator as _I

__all__ = [
    "STATE_NAMES", "OUTCOMES", "SectionPoint", "project_to_section", "project_many",
    "BasinSlice", "BasinRays", "classify_states", "slice_grid", "ray_radii", "gait_scales",
    "slice_summary", "ray_summary", "perturbation_decay", "branch_of", "default_conv_tol",
    "first_exit", "DEFAULT_CONV_REL",
]

OUTCOMES = ("converged", "walking", "fell", "invalid")

#: Default convergence tolerance relative to the gait's smallest per-coordinate
#: scale (``default_conv_tol``): 1e-2 x half the range of psi over a step, for
#: the paper's gait 1.4e-4.
DEFAULT_CONV_REL = 1e-2

#: Root search for the section constraint: scan step and largest shift (rad).
SCAN_STEP = 0.02
MAX_SHIFT = 1.0

# --------------------------------------------------------------------------
# helpers

def _index(coord) -> int:
    if isinstance(coord, (int, np.integer)):
        if not 0 <= int(coord) < 8:
            raise ValueError(f"coordinate index must be in 0..7, got {coord}")
        return int(coord)
    try:
        return STATE_NAMES.index(str(coord))
    except ValueError:
        raise ValueError(f"unknown coordinate {coord!r}; known: {', '.join(STATE_NAMES)}") from None


def _state_of(fixed_point) -> np.ndarray:
    x = getattr(fixed_point, "state", fixed_point)
    x = np.array(x, dtype=np.float64)
    if x.shape != (8,) or not np.all(np.isfinite(x)):
        raise ValueError(f"fixed point must be 8 finite numbers, got {x!r}")
    return x


def _progress_fn(progress) -> Callable[[str], None] | None:
    if progress is None or progress is False:
        return None
    if progress is True:
        return lambda msg: print(msg, file=sys.stderr, flush=True)
    if callable(progress):
        return progress
    raise TypeError("progress must be None, a bool or a callable taking a string")


def _pdot(x, p) -> tuple[float, float]:
    """(dh_sw/dt, normal force) at state x."""
    f = np.empty(8)
    rhs(x, p, f)
    if not np.all(np.isfinite(f)):
        return float("nan"), float("nan")
    return float(foot_height_rate(x, p)), float(normal_force(x, f, p))


def _dh(x, p, k) -> float:
    """d h_sw / d x_k (configuration coordinate k; complex step, exact to rounding)."""
    g = np.empty(8)
    foot_height_gradient(np.ascontiguousarray(x, dtype=np.float64), p, g)
    return float(g[k])


# --------------------------------------------------------------------------
# the section constraint

@dataclass(frozen=True)
class SectionPoint:
    """A state put on the Poincare section (or why it cannot be).

    state : (8,) the state with ``solve_for`` solved from h_sw = 0 (NaN there
        when no root was found).  valid : on the section, foot moving up,
        compressive stance force.  reason : "" when valid, else in words.
    h_sw, hdot_sw, normal_force : at the returned state (NaN if unavailable).
    """

    state: np.ndarray
    valid: bool
    reason: str
    h_sw: float = float("nan")
    hdot_sw: float = float("nan")
    normal_force: float = float("nan")


def project_to_section(x, params: Parameters | np.ndarray, *, solve_for="theta_sw",
                       branch: int | None = None, start: float | None = None,
                       max_shift: float = MAX_SHIFT, xtol: float = 1e-14) -> SectionPoint:
    """Put state x (8,) on the section h_sw = 0 by solving for one configuration coordinate.

    solve_for : "theta_sw" (default) or another of phi, psi, theta_st (name or index).
    branch : +1 or -1, the sign of d h_sw / d(solve_for) at the wanted root.
        h_sw(theta_sw) has two roots near a post-heelstrike state (legs nearly
        parallel, and legs spread); the gait's root is the one whose sign
        matches the fixed point's (+1 for theta_sw at the paper's gait; use
        ``branch_of(x_star)``).  None: +1 for theta_sw, else the sign at x.
    start : where the search starts (default x[solve_for]).
    Search: from ``start``, scan in steps of SCAN_STEP rad in the direction of
    the root on the branch (h decreasing towards 0 along the branch) for a sign
    change within ``max_shift``, then Brent's method on the bracket (bracketing
    keeps it safe: it cannot jump to the other root or diverge).

    Then checks that the swing foot is moving up (dh_sw/dt > 0), |psi| < pi/2,
    the dynamics are finite and the stance normal force is positive; a state
    failing any is returned with ``valid=False`` and the reason.
    """
    from scipy.optimize import brentq

    p = params.as_array() if isinstance(params, Parameters) else np.asarray(params, float)
    x = np.array(x, dtype=np.float64)
    if x.shape != (8,):
        raise ValueError(f"state must have 8 components, got shape {x.shape}")
    k = _index(solve_for)
    if k > 3:
        raise ValueError(f"solve_for must be a configuration coordinate (phi, psi, theta_st, "
                         f"theta_sw), got {STATE_NAMES[k]}")
    name = STATE_NAMES[k]
    if not np.all(np.isfinite(x)):
        return SectionPoint(x, False, "state is not finite")
    if not abs(x[1]) < 0.5 * math.pi:
        return SectionPoint(x, False, f"bank |psi|={abs(x[1]):.3g} >= pi/2")
    y = x.copy()
    t0 = float(x[k] if start is None else start)

    def h(t):
        y[k] = t
        return float(foot_height(y, p))

    if branch is None:
        branch = 1 if k == 3 else (1 if _dh(x, p, k) >= 0 else -1)
    b = 1 if branch >= 0 else -1
    h0 = h(t0)
    if not math.isfinite(h0):
        return SectionPoint(x, False, "swing-foot height is not finite")
    if h0 == 0.0:
        root = t0
    else:
        # Along the branch h rises with b*t: the root lies in direction -b*sign(h0).
        direction = -b * (1.0 if h0 > 0 else -1.0)
        lo_t, lo_h = t0, h0
        root = None
        n = int(math.ceil(max_shift / SCAN_STEP))
        for i in range(1, n + 1):
            t1 = t0 + direction * min(i * SCAN_STEP, max_shift)
            h1 = h(t1)
            if not math.isfinite(h1):
                break
            if (h1 > 0) != (lo_h > 0) or h1 == 0.0:
                root = brentq(h, min(lo_t, t1), max(lo_t, t1), xtol=xtol,
                              rtol=4 * np.finfo(float).eps, maxiter=200)
                break
            lo_t, lo_h = t1, h1
        if root is None:
            y[k] = x[k]
            xs = y.copy()
            xs[k] = np.nan
            return SectionPoint(xs, False, f"no root of h_sw = 0 for {name} on the gait's branch "
                                           f"within {max_shift:g} rad of {t0:.4f}")
    y[k] = root
    hr = float(foot_height(y, p))
    slope = _dh(y, p, k)
    if not (slope * b > 0):
        return SectionPoint(y.copy(), False, f"root of h_sw = 0 for {name} is not on the gait's "
                                             f"branch (dh_sw/d{name}={slope:.3g})", hr)
    hd, n0 = _pdot(y, p)
    if not (math.isfinite(hd) and math.isfinite(n0)):
        return SectionPoint(y.copy(), False, "dynamics are not finite at this state", hr, hd, n0)
    if not hd > 0:
        return SectionPoint(y.copy(), False, f"swing foot not moving up (dh_sw/dt={hd:.3g} <= 0)",
                            hr, hd, n0)
    if not n0 > 0:
        return SectionPoint(y.copy(), False, f"stance foot would lift off at the start "
                                             f"(normal force {n0:.3g} <= 0)", hr, hd, n0)
    return SectionPoint(y.copy(), True, "", hr, hd, n0)


def branch_of(x_star, params, solve_for="theta_sw") -> int:
    """Sign of d h_sw / d(solve_for) at a state on the section (the gait's root branch)."""
    p = params.as_array() if isinstance(params, Parameters) else np.asarray(params, float)
    return 1 if _dh(np.asarray(x_star, float), p, _index(solve_for)) >= 0 else -1


def project_many(X, params, *, solve_for="theta_sw", branch: int | None = None,
                 start: float | None = None) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """:func:`project_to_section` of every row of X (m, 8): (states, valid (m,), reasons)."""
    X = np.asarray(X, dtype=np.float64)
    out = np.empty_like(X)
    valid = np.zeros(X.shape[0], dtype=bool)
    reasons = []
    for i, x in enumerate(X):
        sp = project_to_section(x, params, solve_for=solve_for, branch=branch, start=start)
        out[i] = sp.state
        valid[i] = sp.valid
        reasons.append(sp.reason)
    return out, valid, reasons


# --------------------------------------------------------------------------
# classification of many states

def _chunks(m: int, threads: int):
    size = max(16 * threads, int(math.ceil(m / 20)))
    for a in range(0, m, size):
        yield a, min(m, a + size)


def classify_states(X, params: Parameters, x_star, *, n_steps: int, conv_tol: float,
                    options: Options | None = None, threads: int | None = None,
                    progress=None, label: str = "states", valid=None,
                    reasons=None) -> pd.DataFrame:
    """Iterate the step map from each row of X (m, 8) (already on the section) and classify.

    valid, reasons : from :func:`project_many`; rows not valid are ``invalid``
    without simulation.  Returns a DataFrame with one row per state: outcome,
    status, reason, steps, final_dist (max norm to x_star after the last step).
    """
    X = np.ascontiguousarray(np.asarray(X, dtype=np.float64))
    m = X.shape[0]
    if valid is None:
        valid = np.all(np.isfinite(X), axis=1)
    if reasons is None:
        reasons = ["" if v else "state is not finite" for v in valid]
    if not (n_steps >= 1):
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    if not (conv_tol > 0 and math.isfinite(conv_tol)):
        raise ValueError(f"conv_tol must be a positive number, got {conv_tol}")
    opts = options or Options()
    walker = Walker(params, opts)
    p = params.as_array()
    xs = np.ascontiguousarray(np.asarray(x_star, dtype=np.float64))
    thr = default_threads() if threads is None else int(threads)
    say = _progress_fn(progress)

    status = np.full(m, -2, dtype=np.int64)
    steps = np.zeros(m, dtype=np.int64)
    dist = np.full(m, np.nan)
    XF = np.full((m, 8), np.nan)
    # Rows in a fixed pseudo-random order: neighbouring cells of a grid cost alike
    # (a basin takes ~50 steps per cell, a fall 1-3), and numba splits each batch
    # into equal contiguous blocks per thread, so grid order would load one thread
    # only.  Rows are independent: the order changes nothing but the balance.
    idx = np.flatnonzero(valid)
    idx = idx[np.random.default_rng(12345).permutation(len(idx))]
    t0 = time.perf_counter()
    done = 0
    with thread_count(thr):
        for a, b in _chunks(len(idx), thr):
            rows = idx[a:b]
            Xc = np.ascontiguousarray(X[rows])
            st = np.empty(len(rows), dtype=np.int64)
            ns = np.empty(len(rows), dtype=np.int64)
            fd = np.empty(len(rows))
            xf = np.empty((len(rows), 8))
            iterate_batch(Xc, p, int(n_steps), xs, float(conv_tol), opts.rtol, opts.atol,
                          opts.t_max, opts.max_steps, opts.hip_min, opts.ground_tol,
                          st, ns, fd, xf, bool(getattr(opts, "allow_scuff", False)))
            status[rows], steps[rows], dist[rows], XF[rows] = st, ns, fd, xf
            done += len(rows)
            if say:
                el = time.perf_counter() - t0
                say(f"{label}: {done}/{len(idx)} simulated ({100 * done / max(1, len(idx)):.0f}%), "
                    f"{el:.1f} s elapsed" + (f", ~{el / done * (len(idx) - done):.0f} s left"
                                             if done < len(idx) else ""))
    outcome = np.empty(m, dtype=object)
    status_name = np.empty(m, dtype=object)
    reason = np.empty(m, dtype=object)
    for i in range(m):
        s = int(status[i])
        if s == -2:
            outcome[i], status_name[i], reason[i] = "invalid", "invalid_state", reasons[i]
        elif s == -1:
            outcome[i], status_name[i] = "walking", "walking"
            reason[i] = f"still walking after {n_steps} steps (distance {dist[i]:.3g})"
        elif s == _I.STATUS_OK:
            outcome[i], status_name[i] = "converged", "converged"
            reason[i] = f"within {conv_tol:.3g} of the fixed point after {steps[i]} steps"
        else:
            name = STATUS_NAMES.get(s, f"status_{s}")
            # X_final holds the state the failing step started from: rerun it for the reason.
            first = steps[i] == 0
            r = walker.step(XF[i], ground_tol=None if first else np.inf)
            if first and s == _I.STATUS_INVALID:
                outcome[i], status_name[i] = "invalid", "invalid_state"
                reason[i] = r.reason
            else:
                outcome[i], status_name[i] = "fell", name
                reason[i] = f"step {steps[i] + 1}: {r.reason}"
    return pd.DataFrame({
        "outcome": pd.Categorical(outcome, categories=list(OUTCOMES)),
        "status": status_name.astype(str),
        "reason": reason.astype(str),
        "steps": steps,
        "final_dist": dist,
    })


# --------------------------------------------------------------------------
# slices

@dataclass(frozen=True)
class BasinSlice:
    """A basin slice: a grid over two free coordinates, the others at the fixed point.

    table : one row per cell -- i_a, i_b (grid indices), coord_a, coord_b
        (names), delta_a, delta_b (perturbations), value_a, value_b (perturbed
        values), outcome, status, reason, steps, final_dist, and the
        projected initial state x0_<name> (8 columns).
    The remaining fields record the settings; ``summary`` the counts.
    """

    table: pd.DataFrame
    coord_a: str
    coord_b: str
    deltas_a: np.ndarray
    deltas_b: np.ndarray
    x_star: np.ndarray
    n_steps: int
    conv_tol: float
    solve_for: str
    seconds: float
    summary: dict = field(default_factory=dict)


def slice_grid(fixed_point, params: Parameters, coord_a, range_a, n_a: int, coord_b, range_b,
               n_b: int, *, n_steps: int = 80, conv_tol: float | None = None,
               conv_rel: float = DEFAULT_CONV_REL, solve_for="theta_sw",
               options: Options | None = None, threads: int | None = None,
               progress=None) -> BasinSlice:
    """Basin slice over (coord_a, coord_b): an n_a x n_b grid of perturbations of q*.

    fixed_point : FixedPointResult or q* (8,).  range_a, range_b : (lo, hi)
    perturbations added to q* (inclusive, ``np.linspace``; an odd n over a
    symmetric range contains 0).  Every cell is put on the section (solving
    for ``solve_for``, which cannot be one of the two coordinates), then
    iterated up to ``n_steps`` steps.  conv_tol : max-norm distance to q* for
    ``converged``; default :func:`default_conv_tol` (``conv_rel`` x the gait's
    smallest coordinate scale).
    threads : numba threads (default: PASSIVEWALK_THREADS or 1).  progress :
    True (stderr) or a callable taking a message.
    """
    t_start = time.perf_counter()
    xs = _state_of(fixed_point)
    ia, ib, ks = _index(coord_a), _index(coord_b), _index(solve_for)
    if ia == ib:
        raise ValueError(f"the two slice coordinates must differ, got {STATE_NAMES[ia]} twice")
    if ks in (ia, ib):
        raise ValueError(f"{STATE_NAMES[ks]} is solved from the section constraint; slice other "
                         "coordinates or choose another solve_for")
    for nm, n in (("n_a", n_a), ("n_b", n_b)):
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f"{nm} must be a positive integer, got {n!r}")
    da = np.linspace(float(range_a[0]), float(range_a[1]), int(n_a))
    db = np.linspace(float(range_b[0]), float(range_b[1]), int(n_b))
    if conv_tol is None:
        conv_tol = default_conv_tol(xs, params, solve_for=ks, conv_rel=conv_rel, options=options)
    A, B = np.meshgrid(np.arange(n_a), np.arange(n_b), indexing="ij")
    A, B = A.ravel(), B.ravel()
    X = np.tile(xs, (len(A), 1))
    X[:, ia] += da[A]
    X[:, ib] += db[B]
    br = branch_of(xs, params, ks)
    Xp, valid, reasons = project_many(X, params, solve_for=ks, branch=br)
    label = f"basin slice {STATE_NAMES[ia]} x {STATE_NAMES[ib]} ({n_a}x{n_b})"
    cls = classify_states(Xp, params, xs, n_steps=n_steps, conv_tol=conv_tol, options=options,
                          threads=threads, progress=progress, label=label, valid=valid,
                          reasons=reasons)
    table = pd.DataFrame({
        "i_a": A, "i_b": B,
        "coord_a": STATE_NAMES[ia], "coord_b": STATE_NAMES[ib],
        "delta_a": da[A], "delta_b": db[B],
        "value_a": xs[ia] + da[A], "value_b": xs[ib] + db[B],
    })
    table = pd.concat([table, cls], axis=1)
    for j, nm in enumerate(STATE_NAMES):
        table[f"x0_{nm}"] = Xp[:, j]
    return BasinSlice(table=table, coord_a=STATE_NAMES[ia], coord_b=STATE_NAMES[ib],
                      deltas_a=da, deltas_b=db, x_star=xs, n_steps=int(n_steps),
                      conv_tol=float(conv_tol), solve_for=STATE_NAMES[ks],
                      seconds=time.perf_counter() - t_start, summary=slice_summary(table))


def slice_summary(table: pd.DataFrame) -> dict:
    """Counts and fractions of outcomes in a slice (or any classified) table.

    converged_fraction is of all cells; converged_fraction_valid of the valid
    (not ``invalid``) ones.  steps_*: steps to converge of the converged cells.
    """
    n = len(table)
    counts = {o: int((table["outcome"] == o).sum()) for o in OUTCOMES}
    n_valid = n - counts["invalid"]
    conv = table.loc[table["outcome"] == "converged", "steps"]
    out = {"n_cells": n, "n_valid": n_valid}
    out.update({f"n_{o}": c for o, c in counts.items()})
    out["converged_fraction"] = counts["converged"] / n if n else float("nan")
    out["converged_fraction_valid"] = counts["converged"] / n_valid if n_valid else float("nan")
    out["steps_median"] = float(conv.median()) if len(conv) else float("nan")
    out["steps_max"] = int(conv.max()) if len(conv) else 0
    fell = table.loc[table["outcome"] == "fell", "status"].value_counts()
    out["fell_by_status"] = {str(k): int(v) for k, v in fell.items()}
    return out


# --------------------------------------------------------------------------
# rays

def gait_scales(fixed_point, params: Parameters, options: Options | None = None) -> np.ndarray:
    """Per-coordinate perturbation scales (8,): half the range of each state component
    over one stance phase of the gait (recorded from q*).  Angles and rates of the
    paper's gait: phi 0.099, psi 0.014, theta_st 0.147, theta_sw 0.294, dphi 0.17,
    dpsi 0.057, dtheta_st 0.47, dtheta_sw 0.50."""
    xs = _state_of(fixed_point)
    r = Walker(params, options).step(xs, ground_tol=np.inf, record=4000)
    if not r.success:
        raise ValueError(f"gait_scales: the step from the fixed point failed: {r.reason}")
    X = r.details["x"]
    s = 0.5 * (X.max(axis=0) - X.min(axis=0))
    return np.where(s > 0, s, 1.0)


def default_conv_tol(fixed_point, params: Parameters, *, solve_for="theta_sw",
                     conv_rel: float = DEFAULT_CONV_REL, options: Options | None = None) -> float:
    """The default convergence tolerance of a gait: conv_rel x the smallest gait scale
    (:func:`gait_scales`) of the free coordinates -- for the paper's gait
    1e-2 x 0.01397 (psi) = 1.4e-4.  The same for every slice and ray of a gait,
    so that ``converged`` means the same everywhere."""
    ks = _index(solve_for)
    sc = gait_scales(fixed_point, params, options)
    return float(conv_rel * np.min(np.delete(sc, ks)))


@dataclass(frozen=True)
class BasinRays:
    """Basin radii along random directions of the section.

    rays : one row per ray -- ray, radius (largest radius found to converge:
        the bisection's lower end), radius_hi (its upper end, first radius
        found not to converge; inf if censored), bounded_by (outcome/status
        at radius_hi), censored (every sample converged: radius >= r_max),
        star_shaped (no sample beyond the first non-converging one converged),
        outer_radius (largest converging sample radius), n_evals, and the unit
        direction d_<name> (8 columns; 0 for the solved coordinate).
    samples : every evaluated point: ray, r, phase ("sample" / "bisect"),
        outcome, status, reason, steps, final_dist.
    Perturbation at radius r along unit direction d: delta = r * scales * d
    (before projection onto the section).
    """

    rays: pd.DataFrame
    samples: pd.DataFrame
    scales: np.ndarray
    coords: tuple[str, ...]
    x_star: np.ndarray
    r_max: float
    n_steps: int
    conv_tol: float
    seed: int
    solve_for: str
    seconds: float
    summary: dict = field(default_factory=dict)


def _resolve_scales(scales, fixed_point, params, options) -> np.ndarray:
    if isinstance(scales, str):
        if scales == "gait":
            return gait_scales(fixed_point, params, options)
        if scales == "unit":
            return np.ones(8)
        raise ValueError(f"scales must be 'gait', 'unit', a dict or 8 numbers, got {scales!r}")
    if isinstance(scales, dict):
        out = np.ones(8)
        for k, v in scales.items():
            out[_index(k)] = float(v)
        return out
    s = np.asarray(scales, dtype=float)
    if s.shape != (8,):
        raise ValueError(f"scales must have 8 components, got shape {s.shape}")
    if not np.all(np.isfinite(s) & (s > 0)):
        raise ValueError("scales must be positive finite numbers")
    return s


def first_exit(converged, radii):
    """Where rays leave the basin, from samples: converged (k, n) bool at increasing radii (n,).

    Returns (lo, hi, star_shaped, outer, j_first) per ray: the first
    non-converging sample radius hi (inf if none: censored) and the radius
    before it lo (0 if it is the first sample; the fixed point itself is in
    the basin); star_shaped False when a sample beyond hi converges again;
    outer the largest converging sample radius (0 if none); j_first the index
    of the first non-converging sample (-1 if none).
    """
    conv = np.asarray(converged, dtype=bool)
    r = np.asarray(radii, dtype=float)
    k = conv.shape[0]
    lo, hi = np.zeros(k), np.full(k, np.inf)
    star, outer = np.ones(k, dtype=bool), np.zeros(k)
    jf = np.full(k, -1, dtype=int)
    for i in range(k):
        bad = np.flatnonzero(~conv[i])
        good = np.flatnonzero(conv[i])
        if len(good):
            outer[i] = r[good[-1]]
        if len(bad):
            jf[i] = bad[0]
            hi[i] = r[bad[0]]
            lo[i] = r[bad[0] - 1] if bad[0] > 0 else 0.0
            star[i] = not (len(good) and good[-1] > bad[0])
    return lo, hi, star, outer, jf


def ray_radii(fixed_point, params: Parameters, *, k: int = 64, seed: int = 0, scales="gait",
              coords=None, r_max: float = 0.6, n_samples: int = 24, n_bisect: int = 6,
              n_steps: int = 80, conv_tol: float | None = None,
              conv_rel: float = DEFAULT_CONV_REL, solve_for="theta_sw",
              options: Options | None = None, threads: int | None = None, progress=None,
              ray_offset: int = 0) -> BasinRays:
    """Basin radius along ``k`` random directions in the section (seeded, reproducible).

    Directions: standard normal vectors in the free coordinates ``coords``
    (default: the 7 besides ``solve_for``), normalized; drawn from
    ``np.random.default_rng(seed)``; ``ray_offset`` skips that many directions
    first, so that batches (ray_offset=0, k), (k, k), ... of one seed are the
    rays of one big study.  A perturbation of radius r is r * scales * d,
    projected onto the section.  scales : "gait" (:func:`gait_scales`), "unit",
    a {name: scale} dict (others 1) or 8 numbers.

    Along each ray: sample r_max * j / n_samples, j = 1..n_samples; the first
    non-converging sample r_f bounds the basin; bisect ``n_bisect`` times
    between the last converging radius below it (or 0) and r_f.  If a sample
    beyond r_f converges again the basin is not star-shaped along that ray
    (``star_shaped`` False, ``outer_radius`` the largest converging sample).
    conv_tol : default :func:`default_conv_tol` (as for slices).
    """
    t_start = time.perf_counter()
    xs = _state_of(fixed_point)
    ks = _index(solve_for)
    if coords is None:
        free = [i for i in range(8) if i != ks]
    else:
        free = sorted({_index(c) for c in coords})
        if ks in free:
            raise ValueError(f"{STATE_NAMES[ks]} is solved from the section constraint; it "
                             "cannot be a ray coordinate")
    if not free:
        raise ValueError("no coordinates to perturb")
    if not (isinstance(k, (int, np.integer)) and k >= 1):
        raise ValueError(f"k must be a positive integer, got {k!r}")
    if not (r_max > 0 and n_samples >= 1 and n_bisect >= 0):
        raise ValueError("r_max must be > 0, n_samples >= 1, n_bisect >= 0")
    sc = _resolve_scales(scales, xs, params, options)
    if conv_tol is None:
        conv_tol = default_conv_tol(xs, params, solve_for=ks, conv_rel=conv_rel, options=options)
    rng = np.random.default_rng(seed)
    G = rng.standard_normal((int(ray_offset) + int(k), len(free)))[int(ray_offset):]
    D = np.zeros((int(k), 8))
    D[:, free] = G / np.linalg.norm(G, axis=1, keepdims=True)
    br = branch_of(xs, params, ks)
    say = _progress_fn(progress)
    records = []

    def evaluate(ray_ids, radii, phase, label):
        X = xs + radii[:, None] * sc[None, :] * D[ray_ids]
        X[:, ks] = xs[ks]
        Xp, valid, reasons = project_many(X, params, solve_for=ks, branch=br)
        cls = classify_states(Xp, params, xs, n_steps=n_steps, conv_tol=conv_tol,
                              options=options, threads=threads, progress=say, label=label,
                              valid=valid, reasons=reasons)
        cls.insert(0, "phase", phase)
        cls.insert(0, "r", radii)
        cls.insert(0, "ray", ray_ids + int(ray_offset))
        records.append(cls)
        return cls

    # 1. samples along every ray
    rj = r_max * np.arange(1, n_samples + 1) / n_samples
    ray_ids = np.repeat(np.arange(k), n_samples)
    radii = np.tile(rj, k)
    s = evaluate(ray_ids, radii, "sample", f"basin rays: {k} rays x {n_samples} samples")
    conv = (s["outcome"].to_numpy() == "converged").reshape(k, n_samples)
    o_arr = s["outcome"].astype(str).to_numpy().reshape(k, n_samples)
    st_arr = s["status"].to_numpy().reshape(k, n_samples)
    lo, hi, star, outer, jf = first_exit(conv, rj)
    bounded = np.array(["censored"] * k, dtype=object)
    for i in np.flatnonzero(jf >= 0):
        o = o_arr[i, jf[i]]
        bounded[i] = o if o != "fell" else st_arr[i, jf[i]]
    # 2. bisection of the first boundary crossing (all open rays at once)
    open_ = np.flatnonzero(np.isfinite(hi))
    for it in range(int(n_bisect)):
        if not len(open_):
            break
        mid = 0.5 * (lo[open_] + hi[open_])
        c = evaluate(open_, mid, "bisect",
                     f"basin rays: bisection {it + 1}/{n_bisect} ({len(open_)} rays)")
        ok = c["outcome"].to_numpy() == "converged"
        lo[open_[ok]] = mid[ok]
        hi[open_[~ok]] = mid[~ok]
        for j in np.flatnonzero(~ok):
            bounded[open_[j]] = (c["outcome"].iloc[j] if c["outcome"].iloc[j] != "fell"
                                 else c["status"].iloc[j])
    samples = pd.concat(records, ignore_index=True)
    n_evals = samples.groupby("ray").size().reindex(np.arange(k) + int(ray_offset)).to_numpy()
    rays = pd.DataFrame({
        "ray": np.arange(k) + int(ray_offset),
        "radius": np.where(np.isfinite(hi), lo, r_max),
        "radius_hi": hi,
        "bounded_by": bounded.astype(str),
        "censored": ~np.isfinite(hi),
        "star_shaped": star,
        "outer_radius": outer,
        "n_evals": n_evals,
    })
    for j, nm in enumerate(STATE_NAMES):
        rays[f"d_{nm}"] = D[:, j]
    # Radius in state units (max norm of the perturbation before projection).
    rays["radius_maxnorm"] = rays["radius"].to_numpy() * np.max(np.abs(D * sc[None, :]), axis=1)
    return BasinRays(rays=rays, samples=samples, scales=sc,
                     coords=tuple(STATE_NAMES[i] for i in free), x_star=xs, r_max=float(r_max),
                     n_steps=int(n_steps), conv_tol=float(conv_tol), seed=int(seed),
                     solve_for=STATE_NAMES[ks], seconds=time.perf_counter() - t_start,
                     summary=ray_summary(rays))


def ray_summary(rays: pd.DataFrame) -> dict:
    """Statistics of basin radii (works on concatenated ray tables of several batches).

    Censored rays (radius >= r_max) enter the statistics at r_max (so the
    upper statistics are lower bounds when n_censored > 0)."""
    r = rays["radius"].to_numpy(dtype=float)
    if not len(r):
        return {"k": 0}
    q = np.quantile(r, [0.1, 0.25, 0.5, 0.75, 0.9])
    return {
        "k": int(len(r)),
        "radius_min": float(r.min()), "radius_q10": float(q[0]), "radius_q25": float(q[1]),
        "radius_median": float(q[2]), "radius_mean": float(r.mean()),
        "radius_q75": float(q[3]), "radius_q90": float(q[4]), "radius_max": float(r.max()),
        "radius_maxnorm_min": float(rays["radius_maxnorm"].min())
        if "radius_maxnorm" in rays else float("nan"),
        "n_censored": int(rays["censored"].sum()),
        "n_not_star_shaped": int((~rays["star_shaped"].astype(bool)).sum()),
        "bounded_by": {str(a): int(b) for a, b in rays["bounded_by"].value_counts().items()},
    }


# --------------------------------------------------------------------------
# decay of one perturbation

def perturbation_decay(fixed_point, params: Parameters, perturbation, *, n_steps: int = 40,
                       solve_for="theta_sw", options: Options | None = None) -> pd.DataFrame:
    """Distance to q* step by step after one perturbation.

    perturbation : (8,) added to q* (the ``solve_for`` entry is ignored: the
    state is projected onto the section), or a {name: value} dict.
    Returns a DataFrame: step (0 = the perturbed state), dist_max (max norm),
    dist_2 (Euclidean norm), status (of the step that produced the row;
    iteration stops at the first failure), and the state x_<name>.
    """
    xs = _state_of(fixed_point)
    d = np.zeros(8)
    if isinstance(perturbation, dict):
        for k, v in perturbation.items():
            d[_index(k)] = float(v)
    else:
        d = np.asarray(perturbation, dtype=float).copy()
    ks = _index(solve_for)
    x0 = xs + d
    x0[ks] = xs[ks]
    sp = project_to_section(x0, params, solve_for=ks, branch=branch_of(xs, params, ks))
    if not sp.valid:
        raise ValueError(f"perturbation cannot be put on the section: {sp.reason}")
    w = Walker(params, options)
    rows = []
    x = sp.state
    st = "start"
    for n in range(n_steps + 1):
        e = x - xs
        rows.append({"step": n, "dist_max": float(np.max(np.abs(e))),
                     "dist_2": float(np.linalg.norm(e)), "status": st,
                     **{f"x_{nm}": float(v) for nm, v in zip(STATE_NAMES, x)}})
        if n == n_steps:
            break
        r = w.step(x, ground_tol=None if n == 0 else np.inf)
        if not r.success:
            rows.append({"step": n + 1, "dist_max": np.nan, "dist_2": np.nan, "status": r.status,
                         **{f"x_{nm}": np.nan for nm in STATE_NAMES}})
            break
        x, st = r.state, "ok"
    return pd.DataFrame(rows)
