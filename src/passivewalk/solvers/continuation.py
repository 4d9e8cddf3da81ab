"""Natural-parameter continuation of gaits between parameter sets.

A gait known at parameters p0 is followed along the straight line
p(s) = p0 + s (p1 - p0), s in [0, 1], each fixed point warm-started from a
secant prediction of the previous two; the step in s grows after successes
(never beyond ``max_rel_step`` of relative parameter change) and halves after
failures.  Guards against jumping to another branch: a corrector that lands
far from its prediction (more than half the predicted increment) is rejected
and retried with a smaller step, and a sign change of det(J - I) between
consecutive gaits (a real eigenvalue crossing +1: a fold or a branch point)
ends the path.  A step that cannot be made even at ``min_ds`` ends the path
too: a fold, a fall, or a gait that disappears.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from passivewalk.solvers.fixedpoint import FixedPointResult, find_fixed_point
from passivewalk.model.parameters import PARAM_NAMES, Parameters, ParameterError, ParameterWarning

__all__ = ["ContinuationResult", "continue_gait", "path_parameters"]


@dataclass(frozen=True)
class ContinuationResult:
    """End of a continuation: ``fixed_point`` at ``s_reached`` (1.0 when the target
    was reached).  status "ok" or "not_reached"; reason says why."""

    fixed_point: FixedPointResult | None
    params: Parameters
    s_reached: float
    steps: int
    status: str
    reason: str
    path: list = field(default_factory=list)   # [(s, state, max|lambda|)]

    @property
    def success(self) -> bool:
        return self.status == "ok"


def path_parameters(p0: Parameters, p1: Parameters, s: float) -> Parameters:
    """p0 + s (p1 - p0); exactly p1's values at s = 1 (a0 + (a1 - a0) can miss a1
    by a rounding error, and the last gait of a path is reported at p1)."""
    a0, a1 = p0.as_array(), p1.as_array()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return Parameters.from_array(a1 if s == 1.0 else a0 + s * (a1 - a0))


def _relative_change(p0: Parameters, p1: Parameters) -> float:
    a0, a1 = p0.as_array(), p1.as_array()
    scale = np.maximum(np.abs(a0), 0.05)
    return float(np.max(np.abs(a1 - a0) / scale))


def continue_gait(make_model: Callable[[Parameters], object], p0: Parameters, x0,
                  p1: Parameters, *, max_rel_step: float = 0.02, min_ds: float = 1e-4,
                  tol: float = 1e-12, jacobian: str = "exact", max_steps: int = 2000,
                  progress: Callable[[float], None] | None = None,
                  start: FixedPointResult | None = None,
                  reuse_jacobian: bool = False) -> ContinuationResult:
    """Follow the gait with state x0 at parameters p0 to parameters p1.

    max_rel_step : largest relative parameter change of a first step
        (change / max(|value|, 0.05), the largest over the 13 parameters).
    Every intermediate fixed point is solved to ``tol`` (the final one too).
    At most ``max_steps`` attempted steps (successful or not), so it always ends.
    Returns the last gait reached; never raises for a lost branch.
    start : the gait x0 already solved at p0 to ``tol`` (a converged
        :class:`FixedPointResult` with its Jacobian, e.g. the previous gait along a
        branch): used as the path's first point instead of solving it again (one
        Newton solve, at least one step Jacobian, saved).  Its state is the start;
        x0 is then ignored.
    reuse_jacobian : start each corrector's chord steps from the last gait's
        Jacobian instead of one evaluated at the prediction (one step Jacobian
        saved per step; the gaits agree with the default to the Newton
        tolerance, not to the last bit).
    """
    x0 = np.asarray(x0, dtype=float)
    total = _relative_change(p0, p1)
    if start is not None and start.success and start.jacobian is not None:
        fp0 = start
    else:
        fp0 = find_fixed_point(make_model(p0), x0, tol=tol, jacobian=jacobian)
    if not fp0.success:
        return ContinuationResult(fp0, p0, 0.0, 0, "not_reached",
                                  f"no gait at the starting parameters: {fp0.reason}")
    if total == 0.0:
        return ContinuationResult(fp0, p0, 1.0, 0, "ok", "target equals start",
                                  [(0.0, fp0.state, fp0.max_abs_eigenvalue)])
    ds_max = min(1.0, max_rel_step / total)
    ds = ds_max
    s = 0.0
    hist = [(0.0, fp0.state)]
    path = [(0.0, fp0.state, fp0.max_abs_eigenvalue)]
    fp = fp0
    steps = 0
    last_reason = ""
    attempts = 0
    while s < 1.0:
        attempts += 1
        if attempts > max_steps:
            return ContinuationResult(fp, path_parameters(p0, p1, s), s, steps, "not_reached",
                                      f"continuation step limit {max_steps} reached at s={s:.4g}",
                                      path)
        s_try = min(1.0, s + ds)
        secant = len(hist) >= 2
        if secant:
            (sa, xa), (sb, xb) = hist[-2], hist[-1]
            guess = xb + (xb - xa) * (s_try - sb) / (sb - sa)
        else:
            guess = hist[-1][1]
        try:
            params = path_parameters(p0, p1, s_try)
        except ParameterError as exc:
            last_reason = f"invalid parameters on the path at s={s_try:.4g}: {exc}"
            fp_try = None
        else:
            fp_try = find_fixed_point(make_model(params), guess, tol=tol, jacobian=jacobian,
                                      max_iter=12,
                                      jacobian_guess=fp.jacobian if reuse_jacobian else None)
            if not fp_try.success:
                last_reason = fp_try.reason
        if fp_try is not None and fp_try.success and secant:
            moved = float(np.max(np.abs(fp_try.state - guess)))
            predicted = float(np.max(np.abs(guess - hist[-1][1])))
            if moved > 0.5 * predicted + 1e-8:
                last_reason = (f"corrector moved {moved:.3g} from the prediction "
                               f"(predicted step {predicted:.3g}): possible branch jump")
                fp_try = None
        if fp_try is not None and fp_try.success:
            d0 = np.linalg.det(fp.jacobian - np.eye(8))
            d1 = np.linalg.det(fp_try.jacobian - np.eye(8))
            if np.sign(d0) != np.sign(d1):
                pr = path_parameters(p0, p1, s)
                return ContinuationResult(
                    fp, pr, s, steps, "not_reached",
                    f"fold or branch point between s={s:.4g} and s={s_try:.4g}: a real "
                    "eigenvalue crossed +1 (det(J - I) changed sign)", path)
            s = s_try
            fp = fp_try
            steps += 1
            hist.append((s, fp.state))
            path.append((s, fp.state, fp.max_abs_eigenvalue))
            if progress is not None:
                progress(s)
            ds = min(ds * 1.5, ds_max)
            continue
        ds *= 0.5
        if ds < min_ds:
            pr = path_parameters(p0, p1, s)
            changed = [n for n, a, b in zip(PARAM_NAMES, p0.as_array(), p1.as_array()) if a != b]
            desc = ", ".join(f"{n}={getattr(pr, n):.6g}" for n in changed)
            return ContinuationResult(
                fp, pr, s, steps, "not_reached",
                f"continuation stopped at s={s:.4g} ({desc}): no gait one step further "
                f"(fold, fall or loss of the branch); last failure: {last_reason}", path)
    return ContinuationResult(fp, p1, 1.0, steps, "ok", f"reached in {steps} steps", path)
