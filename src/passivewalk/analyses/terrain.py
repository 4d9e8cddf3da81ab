"""Survival on a rough floor: the mean first-passage time (MFPT), issue 21.

The floor height h_k (l, below the stance plane) is drawn i.i.d. Normal(0, sigma^2)
at each step; walkers start exactly at q*; T is the number of completed steps
before the first failing one (``solvers.rough`` lists the fall checks), and
MFPT(sigma) = E[T].

Both estimators take any step-map-like ``system`` with
- ``start(n)``: (n, d) initial states;
- ``advance(X, H, alive)``: walk the rows of X over the floors H (n, c); returns
  (X_new, completed (n,), cause (n,)), cause 0 for a row that completed all c steps;
- ``causes``: the cause names by code (code 0: alive),
so a toy Markov chain goes through the same code as the walker
(:class:`passivewalk.solvers.rough.RoughFloor`).

Randomness: walker (slot) k draws its floors from its own numpy Generator,
``SeedSequence(seed).spawn(walkers)[k]``, in order, so the results depend on the
seed alone, not on the chunk size or the number of threads.

- :func:`direct_mfpt`: every walker walks until it falls or reaches ``max_steps``.
- :func:`qsd_mfpt`: the rare-event estimator.  A Fleming-Viot population of
  ``walkers`` slots: after each chunk of steps every fallen walker is replaced by a
  copy of a uniformly chosen survivor (its own Generator walks on).  The hazard of
  each step n (falls at step n / walkers alive at step n) gives the survival curve
  S(n) = P(T >= n) = prod_{j<n} (1 - q_j), without a cap.  After a burn-in b the
  population follows the quasi-stationary distribution, whose per-step fall
  probability lambda = 1 - rho_qsd is the pooled hazard of the steps >= b, and
  MFPT = sum_{n=1..b} S(n) + S(b) (1 - lambda) / lambda.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Survival", "direct_mfpt", "qsd_mfpt", "terrain_mfpt"]


@dataclass(frozen=True)
class Survival:
    """MFPT of one sigma (l).  Steps are completed steps before the fall.

    mfpt, stderr, median : E[T], its standard error and the median of T (steps).
    survival : S(n) = P(T >= n) for n = 0, 1, ... (S(0) = 1).
    falls : falls by cause name.  capped : walkers that survived ``max_steps``
    (direct; the mfpt is then a lower bound, status "capped").
    method : "direct" or "qsd".  rate : the quasi-stationary fall probability per
    step (qsd; NaN for direct) and burn_in its b.  walker_steps : steps simulated.
    """

    sigma: float
    method: str
    walkers: int
    seed: int
    mfpt: float
    stderr: float
    median: float
    capped: int
    falls: dict
    survival: np.ndarray
    walker_steps: int
    status: str = "ok"
    reason: str = ""
    rate: float = math.nan
    burn_in: int = 0
    steps: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))

    def to_dict(self, curve: bool = False) -> dict:
        """The record as plain Python values (the survival curve only with ``curve``)."""
        d = {k: getattr(self, k) for k in ("sigma", "method", "walkers", "seed", "mfpt",
                                            "stderr", "median", "capped", "falls",
                                            "walker_steps", "status", "reason", "rate",
                                            "burn_in")}
        d = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in d.items()}
        if curve:
            d["survival"] = [float(v) for v in self.survival]
        return d


def _generators(seed: int, n: int) -> list[np.random.Generator]:
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


def _floors(gens, alive, sigma, c) -> np.ndarray:
    """(n, c) floors: row k from generator k when alive (zeros otherwise)."""
    H = np.zeros((len(gens), c))
    for k in np.flatnonzero(alive):
        H[k] = sigma * gens[k].standard_normal(c)
    return H


def _falls(system, codes) -> dict:
    counts = np.bincount(np.asarray(codes, dtype=np.int64), minlength=len(system.causes))
    return {name: int(counts[i]) for i, name in enumerate(system.causes) if i > 0}


def _check(sigma, walkers, steps_name, steps) -> None:
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma must be finite and >= 0, got {sigma!r}")
    if not (isinstance(walkers, (int, np.integer)) and walkers >= 1):
        raise ValueError(f"walkers must be an integer >= 1, got {walkers!r}")
    if not (isinstance(steps, (int, np.integer)) and steps >= 1):
        raise ValueError(f"{steps_name} must be an integer >= 1, got {steps!r}")


def direct_mfpt(system, sigma: float, walkers: int, seed: int = 0, max_steps: int = 10000,
                chunk: int = 32, progress: Callable[[str], None] | None = None) -> Survival:
    """Direct simulation: ``walkers`` walkers from q* until they fall or complete
    ``max_steps`` steps.  mfpt is the mean of T (a capped walker counts max_steps),
    stderr the sample standard deviation / sqrt(walkers)."""
    _check(sigma, walkers, "max_steps", max_steps)
    gens = _generators(seed, walkers)
    X = system.start(walkers)
    steps = np.zeros(walkers, dtype=np.int64)
    cause = np.zeros(walkers, dtype=np.int64)
    alive = np.ones(walkers, dtype=bool)
    taken = 0
    while alive.any() and taken < max_steps:
        c = min(chunk, max_steps - taken)
        X, comp, ca = system.advance(X, _floors(gens, alive, sigma, c), alive)
        steps[alive] += comp[alive]
        fell = alive & (ca != 0)
        cause[fell] = ca[fell]
        alive &= ~fell
        taken += c
        if progress is not None:
            progress(f"sigma={sigma:g}: step {taken}, {int(alive.sum())} of {walkers} walking")
    capped = int(alive.sum())
    counts = np.bincount(steps, minlength=int(steps.max()) + 2)
    survival = 1.0 - np.concatenate(([0.0], np.cumsum(counts)[:-1])) / walkers
    if capped:
        survival = survival[:max_steps + 1]          # S(n) unknown beyond the cap
    sd = float(np.std(steps, ddof=1)) if walkers > 1 else math.nan
    status, reason = "ok", f"{walkers} walkers, all fell"
    if capped:
        status = "capped"
        reason = f"{capped} of {walkers} walkers completed max_steps={max_steps}: mfpt is a lower bound"
    return Survival(sigma=float(sigma), method="direct", walkers=walkers, seed=seed,
                    mfpt=float(steps.mean()), stderr=sd / math.sqrt(walkers),
                    median=float(np.median(steps)), capped=capped, falls=_falls(system, cause),
                    survival=survival, walker_steps=int(steps.sum() + walkers - capped),
                    status=status, reason=reason, steps=steps)


def qsd_mfpt(system, sigma: float, walkers: int, seed: int = 0, steps: int = 2000,
             burn_in: int = 200, chunk: int = 8,
             progress: Callable[[str], None] | None = None) -> Survival:
    """Rare-event estimate: the quasi-stationary escape rate of a Fleming-Viot
    population of ``walkers`` slots over ``steps`` steps (module docstring).

    stderr: the tail's relative error sqrt(1/K + (1 - S(b)) / (S(b) N)) for K falls
    after the burn-in (Poisson counting) and N walkers, in quadrature with the
    burn-in part's, bounded by sum_n sqrt(S(n)(1 - S(n)) / N).  falls are counted over the whole run (they are
    falls of the quasi-stationary population, not first passages from q*).
    """
    _check(sigma, walkers, "steps", steps)
    if not (isinstance(burn_in, (int, np.integer)) and 0 <= burn_in < steps):
        raise ValueError(f"burn_in must be an integer in [0, steps), got {burn_in!r}")
    gens = _generators(seed, walkers + 1)
    pick = gens.pop()
    X = system.start(walkers)
    alive = np.ones(walkers, dtype=bool)
    fallen_n = np.zeros(steps, dtype=np.int64)      # falls at step n (0-based)
    at_risk = np.zeros(steps, dtype=np.int64)       # walkers attempting step n
    cause_all = []
    taken = 0
    while taken < steps:
        c = min(chunk, steps - taken)
        X, comp, ca = system.advance(X, _floors(gens, alive, sigma, c), alive)
        fell = ca != 0
        for j in range(c):
            at_risk[taken + j] = walkers - int(np.sum(fell & (comp < j)))
            fallen_n[taken + j] = int(np.sum(fell & (comp == j)))
        cause_all.append(ca[fell])
        taken += c
        if fell.all():
            return _qsd_failed(system, sigma, walkers, seed, taken, cause_all)
        if fell.any():
            survivors = np.flatnonzero(~fell)
            for k in np.flatnonzero(fell):
                X[k] = X[survivors[pick.integers(len(survivors))]]
        if progress is not None:
            progress(f"sigma={sigma:g}: step {taken} of {steps}, {int(fallen_n.sum())} falls")
    hazard = fallen_n / at_risk
    survival = np.concatenate(([1.0], np.cumprod(1.0 - hazard)))
    k_tail = int(fallen_n[burn_in:].sum())
    lam = k_tail / float(at_risk[burn_in:].sum())
    falls = _falls(system, np.concatenate(cause_all))
    if k_tail == 0:
        return Survival(sigma=float(sigma), method="qsd", walkers=walkers, seed=seed,
                        mfpt=math.inf, stderr=math.nan, median=math.nan, capped=0,
                        falls=falls, survival=survival, walker_steps=int(at_risk.sum()),
                        status="no_falls", rate=0.0, burn_in=burn_in,
                        reason=f"no falls after the burn-in of {burn_in} steps: "
                               f"raise steps or walkers")
    s_b = survival[burn_in]
    tail = s_b * (1.0 - lam) / lam
    head = float(survival[1:burn_in + 1].sum())
    se_tail = tail * math.sqrt(1.0 / k_tail + (1.0 - s_b) / (s_b * walkers))
    sh = survival[1:burn_in + 1]
    se_head = float(np.sum(np.sqrt(sh * (1.0 - sh) / walkers)))   # bound: fully correlated
    return Survival(sigma=float(sigma), method="qsd", walkers=walkers, seed=seed,
                    mfpt=head + tail, stderr=math.hypot(se_tail, se_head),
                    median=_median(survival, lam), capped=0, falls=falls, survival=survival,
                    walker_steps=int(at_risk.sum()), rate=lam, burn_in=burn_in,
                    reason=f"{k_tail} falls after the burn-in of {burn_in} steps, "
                           f"{int(fallen_n.sum())} in all")


def _median(survival: np.ndarray, lam: float) -> float:
    """Median of T from S(n) = P(T >= n), extended geometrically with (1 - lam)."""
    below = np.flatnonzero(survival <= 0.5)
    if below.size:
        return float(below[0] - 1)
    n = len(survival) - 1
    return float(n - 1 + math.ceil(math.log(0.5 / survival[n]) / math.log1p(-lam)))


def _qsd_failed(system, sigma, walkers, seed, taken, cause_all) -> Survival:
    return Survival(sigma=float(sigma), method="qsd", walkers=walkers, seed=seed,
                    mfpt=math.nan, stderr=math.nan, median=math.nan, capped=0,
                    falls=_falls(system, np.concatenate(cause_all)), survival=np.empty(0),
                    walker_steps=0, status="population_died",
                    reason=f"all {walkers} walkers fell in one chunk by step {taken}: "
                           f"use more walkers or the direct method")


def terrain_mfpt(system, sigma: float, walkers: int, seed: int = 0, max_steps: int = 2000,
                 method: str = "auto", burn_in: int | None = None,
                 progress: Callable[[str], None] | None = None) -> Survival:
    """MFPT at sigma by ``method``: "direct", "qsd" (``max_steps`` steps, burn-in
    ``burn_in``, default max_steps // 5) or "auto": direct, and qsd over the same
    number of steps when some walkers complete max_steps."""
    if method not in ("auto", "direct", "qsd"):
        raise ValueError(f"method must be auto, direct or qsd, got {method!r}")
    b = max_steps // 5 if burn_in is None else burn_in
    if method == "qsd":
        return qsd_mfpt(system, sigma, walkers, seed, max_steps, b, progress=progress)
    res = direct_mfpt(system, sigma, walkers, seed, max_steps, progress=progress)
    if method == "direct" or res.capped == 0:
        return res
    return qsd_mfpt(system, sigma, walkers, seed, max_steps, b, progress=progress)
