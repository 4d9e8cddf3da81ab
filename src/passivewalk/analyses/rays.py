"""Basin radii of a gait along random rays on the Poincaré section.

:func:`ray_radii` samples each ray out to ``r_max`` (in units of the gait's
per-coordinate scales), then bisects the first exit; :func:`ray_summary` gives
the radius statistics.  Outcomes as in :mod:`passivewalk.analyses.basin`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from passivewalk.analyses.section import (DEFAULT_CONV_REL, branch_of, classify_states,
                                          coord_index, default_conv_tol, fixed_point_state,
                                          gait_scales, progress_callback, project_many)
from passivewalk.model.names import STATE_NAMES
from passivewalk.model.parameters import Parameters
from passivewalk.solvers.stepmap import Options

__all__ = ["BasinRays", "first_exit", "ray_radii", "ray_summary"]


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
            out[coord_index(k)] = float(v)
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
    xs = fixed_point_state(fixed_point)
    ks = coord_index(solve_for)
    if coords is None:
        free = [i for i in range(8) if i != ks]
    else:
        free = sorted({coord_index(c) for c in coords})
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
    say = progress_callback(progress)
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


