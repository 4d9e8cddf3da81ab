"""Branches of fixed points: pseudo-arclength continuation in (state, parameter).

A *problem* (:class:`BranchProblem`) is a one-parameter family of step maps
``make_model(value)``, each offering the step-map interface of
:mod:`passivewalk.solvers.fixedpoint` (``step`` and ``step_jacobian``, results
with ``state``, ``period``, ``min_clearance``, ``min_normal_force``, ``status``,
``reason``, ``jacobian``).  The walker and synthetic maps (tests) use the same
code path.

Unknowns X = (x, p) in R^(n+1).  From a point X_k with unit tangent t_k the
predictor is X_k + ds t_k; the corrector is Newton on

    P(x, p) - x = 0,      t_k . (X - X_k) = ds

with the matrix [[J - I, P_p], [t_k^T]]: J = dP/dx from the model (the walker's
exact variational Jacobian), P_p = dP/dp by central differences with step
h = ``fd_step`` max(1, |p|) (default 1e-5: truncation ~h^2 ~1e-10 relative, noise
from the integration ~rtol/h ~1e-7).  P_p only shapes the Newton matrix and the
tangent, so it affects the convergence rate and the path taken, not the points
found (they solve P(x, p) = x to ``tol``) nor the located events (test functions
use J only), except the fold/branch-point label (sign of the tangent's p part).
The new tangent solves [[J - I, P_p], [t_k^T]] t = e_(n+1), normalized, so it
keeps the orientation of t_k: folds are passed through.

Guards against jumping to another branch: a corrected point farther than
``max_corrector_distance`` * ds from its prediction, or a tangent turning by more
than ``max_angle`` (rad) in one step, is rejected and the step halved.  Steps
grow by ``growth`` after easy corrections (<= 3 Newton iterations) up to
``ds_max``; a step that fails below ``ds_min`` ends the branch with a ``lost``
event saying why.  Events (see :mod:`passivewalk.solvers.bifurcation`) are
located between consecutive points by Brent's method on the test function of
points re-corrected on the pseudo-arclength hyperplane of the earlier point.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from passivewalk.solvers.bifurcation import (SMOOTH_TESTS, TRIVIAL_TOL, critical_eigenvalue,
                                             is_neimark_sacker, locate_zero, smooth_test_values,
                                             split_eigenvalues)

__all__ = ["MapResult", "Iterated", "Boundary", "BranchProblem", "BranchSettings",
           "BranchResult", "continue_branch", "follow_branch", "switch_period_doubling"]


@dataclass(frozen=True)
class MapResult:
    """A step-map result for models other than the walker (synthetic maps, P^k)."""

    state: np.ndarray
    period: float = 1.0
    min_clearance: float = 1.0
    min_normal_force: float = 1.0
    status: str = "ok"
    reason: str = "ok"
    jacobian: np.ndarray | None = None

    @property
    def success(self) -> bool:
        return self.status == "ok"


class Iterated:
    """P^k of a step-map model: k steps composed.  period is the sum of the k step
    times, min_clearance / min_normal_force the least over the k steps, the
    Jacobian the product J(x_{k-1}) ... J(x_0)."""

    def __init__(self, model, k: int):
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        self.model, self.k = model, k

    def _run(self, x, jac: bool, ground_tol):
        x = np.asarray(x, dtype=float)
        J = np.eye(x.size)
        period, clear, normal = 0.0, math.inf, math.inf
        for i in range(self.k):
            gt = ground_tol if i == 0 else np.inf
            r = self.model.step_jacobian(x, ground_tol=gt) if jac else self.model.step(x, ground_tol=gt)
            if not r.success:
                return MapResult(np.asarray(r.state, float), float("nan"), float("nan"),
                                 float("nan"), r.status, f"step {i + 1} of {self.k}: {r.reason}")
            if jac:
                J = r.jacobian @ J
            period += r.period
            clear, normal = min(clear, r.min_clearance), min(normal, r.min_normal_force)
            x = np.asarray(r.state, float)
        return MapResult(x, period, clear, normal, "ok", f"{self.k} steps", J if jac else None)

    def step(self, x, *, ground_tol: float | None = None) -> MapResult:
        return self._run(x, False, ground_tol)

    def step_jacobian(self, x, *, ground_tol: float | None = None) -> MapResult:
        return self._run(x, True, ground_tol)


@dataclass(frozen=True)
class Boundary:
    """A non-smooth boundary of the admissible gaits: ``func(point) > 0`` inside.

    ``failure_status`` : a step-map status meaning "beyond this boundary" (e.g. the
    walker's ``stance_liftoff``); when the branch is lost with it, the boundary is
    located between the last point and the failure (failures count as negative).
    """

    name: str
    func: Callable[["Point"], float]
    failure_status: str | None = None


@dataclass(frozen=True)
class BranchProblem:
    """A one-parameter family of step maps and how to describe its points.

    make_model(value) -> model (may raise ValueError for invalid parameters).
    n_state : state dimension.  n_trivial : structural zero eigenvalues of J
    (the walker: 1).  describe(value) -> dict of the model's parameters for the
    records.  boundaries : non-smooth boundaries.  steps_per_period : k of P^k.
    """

    make_model: Callable[[float], object]
    n_state: int
    param_name: str = "mu"
    n_trivial: int = 0
    describe: Callable[[float], dict] | None = None
    boundaries: tuple[Boundary, ...] = ()
    steps_per_period: int = 1
    fd_step: float = 1e-5


@dataclass(frozen=True)
class BranchSettings:
    """Step control and stopping rules (arclength in unscaled (x, p) space)."""

    ds0: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.05
    growth: float = 1.5
    max_points: int = 200          # per direction
    tol: float = 1e-12             # max|P(x) - x| of every point
    max_newton: int = 8
    max_corrector_distance: float = 0.5
    max_angle: float = 0.35
    target: float | None = None    # stop where the parameter reaches this value
    bounds: tuple[float, float] = (-math.inf, math.inf)
    directions: tuple[int, ...] = (1, -1)
    event_xtol: float = 1e-13      # Brent tolerance in arclength
    follow_period_doubling: bool = True
    period_doubling_offset: float = 1e-3
    period_two_min_distance: float = 1e-7

    def __post_init__(self):
        if not (0 < self.ds_min <= self.ds0 <= self.ds_max):
            raise ValueError("need 0 < ds_min <= ds0 <= ds_max")
        if self.max_points < 1:
            raise ValueError("max_points must be >= 1")
        if not set(self.directions) <= {1, -1} or not self.directions:
            raise ValueError("directions must be a non-empty subset of (1, -1)")


class _Fail(Exception):
    def __init__(self, status: str, reason: str):
        super().__init__(reason)
        self.status, self.reason = status, reason


@dataclass
class Point:
    """A converged branch point (internal; :func:`_record` makes the public row)."""

    X: np.ndarray
    t: np.ndarray
    s: float
    result: object
    jacobian: np.ndarray
    Pp: np.ndarray
    residual: float
    iterations: int
    nontrivial: np.ndarray = field(default=None)
    trivial: np.ndarray = field(default=None)
    tests: dict = field(default_factory=dict)

    @property
    def x(self):
        return self.X[:-1]

    @property
    def p(self) -> float:
        return float(self.X[-1])

    @property
    def max_abs_eigenvalue(self) -> float:
        return float(np.abs(self.nontrivial[0])) if self.nontrivial.size else 0.0

    @property
    def min_clearance(self) -> float:
        return float(self.result.min_clearance)

    @property
    def min_normal_force(self) -> float:
        return float(self.result.min_normal_force)

    @property
    def stable(self) -> bool:
        return bool(self.max_abs_eigenvalue < 1.0 and self.min_clearance > 0
                    and self.min_normal_force > 0)


@dataclass(frozen=True)
class BranchResult:
    """points, events : lists of JSON-ready dicts (see :func:`_record`, :func:`_event`),
    points in order of (branch_id, arclength)."""

    points: list
    events: list
    param_name: str

    def events_of(self, kind: str) -> list:
        return [e for e in self.events if e["type"] == kind]


# ---------------------------------------------------------------- evaluation

def _model(problem: BranchProblem, p: float):
    try:
        return problem.make_model(p)
    except ValueError as exc:         # ParameterError is a ValueError
        raise _Fail("invalid_parameters", str(exc)) from None


def _evaluate(problem: BranchProblem, x: np.ndarray, p: float):
    r = _model(problem, p).step_jacobian(x, ground_tol=np.inf)
    if not r.success:
        raise _Fail(r.status, r.reason)
    h = problem.fd_step * max(1.0, abs(p))
    sides = []
    for sgn in (1.0, -1.0):
        try:
            rs = _model(problem, p + sgn * h).step(x, ground_tol=np.inf)
            sides.append(np.asarray(rs.state, float) if rs.success else None)
        except _Fail:
            sides.append(None)
    base = np.asarray(r.state, float)
    if sides[0] is not None and sides[1] is not None:
        Pp = (sides[0] - sides[1]) / (2 * h)
    elif sides[0] is not None:
        Pp = (sides[0] - base) / h
    elif sides[1] is not None:
        Pp = (base - sides[1]) / h
    else:
        raise _Fail("parameter_derivative_failed",
                    f"step map fails on both sides of {problem.param_name}={p:.10g} +- {h:.2g}")
    return r, np.asarray(r.jacobian, float), Pp


def _bordered(J, Pp, t):
    n = J.shape[0]
    A = np.empty((n + 1, n + 1))
    A[:n, :n] = J - np.eye(n)
    A[:n, n] = Pp
    A[n] = t
    return A


def _correct(problem, X_guess, X_anchor, t, sigma, settings, s_new) -> Point:
    """Newton on P(x, p) = x, t . (X - X_anchor) = sigma from X_guess."""
    n = problem.n_state
    X = np.array(X_guess, dtype=float)
    for it in range(settings.max_newton + 1):
        if not np.all(np.isfinite(X)):
            raise _Fail("not_converged", "corrector diverged (non-finite iterate)")
        r, J, Pp = _evaluate(problem, X[:n], X[n])
        F = np.asarray(r.state, float) - X[:n]
        c = float(t @ (X - X_anchor) - sigma)
        res = max(float(np.max(np.abs(F))), abs(c))
        if res <= settings.tol or (it == settings.max_newton and res <= 100 * settings.tol):
            return _finish(problem, Point(X, t, s_new, r, J, Pp, res, it))
        if it == settings.max_newton:
            break
        try:
            dX = np.linalg.solve(_bordered(J, Pp, t), -np.concatenate([F, [c]]))
        except np.linalg.LinAlgError:
            raise _Fail("not_converged", "singular corrector matrix") from None
        X = X + dX
    raise _Fail("not_converged", f"corrector residual {res:.3g} after {settings.max_newton} "
                                 "Newton iterations")


def _finish(problem, pt: Point) -> Point:
    nontrivial, trivial = split_eigenvalues(pt.jacobian, problem.n_trivial)
    if trivial.size and np.max(np.abs(trivial)) > TRIVIAL_TOL:
        raise _Fail("trivial_eigenvalue",
                    f"structural zero eigenvalue not found (smallest |lambda| "
                    f"{np.max(np.abs(trivial)):.3g} > {TRIVIAL_TOL:g})")
    pt.nontrivial, pt.trivial = nontrivial, trivial
    pt.tests = smooth_test_values(pt.jacobian, nontrivial, trivial)
    for b in problem.boundaries:
        pt.tests[b.name] = float(b.func(pt))
    return pt


def _tangent(pt: Point, t_prev: np.ndarray) -> np.ndarray:
    n = pt.jacobian.shape[0]
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    tau = np.linalg.solve(_bordered(pt.jacobian, pt.Pp, t_prev), rhs)
    return tau / np.linalg.norm(tau)


def _initial_tangent(pt: Point, direction: int) -> np.ndarray:
    n = pt.jacobian.shape[0]
    A = np.empty((n, n + 1))
    A[:, :n] = pt.jacobian - np.eye(n)
    A[:, n] = pt.Pp
    t = np.linalg.svd(A)[2][-1]
    if t[n] * direction < 0 or (t[n] == 0 and direction < 0):
        t = -t
    return t / np.linalg.norm(t)


# ---------------------------------------------------------------- records

def _cplx(z) -> list[float]:
    return [float(np.real(z)), float(np.imag(z))]


def _record(problem, pt: Point, branch_id: int, ptype: str, direction: int) -> dict:
    d = {"branch_id": branch_id, "steps_per_period": problem.steps_per_period,
         "point_type": ptype, "arclength": direction * pt.s, "param_name": problem.param_name,
         "param_value": pt.p}
    if problem.describe is not None:
        d.update(problem.describe(pt.p))
    d.update({
        "state": [float(v) for v in pt.x],
        "period": float(pt.result.period),
        "eigenvalues": [_cplx(z) for z in pt.nontrivial],
        "trivial_eigenvalues": [_cplx(z) for z in pt.trivial],
        "max_abs_eigenvalue": pt.max_abs_eigenvalue,
        "min_clearance": pt.min_clearance,
        "min_normal_force": pt.min_normal_force,
        "stable": pt.stable,
        "residual": pt.residual,
        "newton_iterations": pt.iterations,
        "tangent_param": float(pt.t[-1] * direction),
    })
    for k, v in pt.tests.items():
        d[f"test_{k}"] = v
    return d


def _event(problem, kind, pt: Point | None, branch_id, direction, reason, *, located=True,
           fallback: Point | None = None) -> dict:
    src = pt if pt is not None else fallback
    ev = critical_eigenvalue(kind, src.nontrivial)
    d = {"type": kind, "param": problem.param_name, "value": src.p,
         "eigenvalue": _cplx(ev),
         "angle": float(abs(np.angle(ev))) if kind == "neimark_sacker" else None,
         "state": [float(v) for v in src.x], "period": float(src.result.period),
         "arclength": direction * src.s, "branch_id": branch_id,
         "steps_per_period": problem.steps_per_period, "located": bool(located),
         "reason": reason, "max_abs_eigenvalue": src.max_abs_eigenvalue,
         "min_clearance": src.min_clearance, "min_normal_force": src.min_normal_force,
         "tangent": [float(v) for v in src.t]}
    if problem.describe is not None:
        d["params"] = problem.describe(src.p)
    return d


# ---------------------------------------------------------------- events

_MEANING = {
    "fold": "fold (turning point): a real eigenvalue crosses +1 and the branch turns back",
    "branch_point": "branch point: a real eigenvalue crosses +1 without a turn",
    "period_doubling": "period doubling: a real eigenvalue crosses -1",
    "neimark_sacker": "Neimark-Sacker: a complex pair crosses the unit circle",
}


def _locate_events(problem, a: Point, b: Point, ds, settings, branch_id, direction):
    """Events between consecutive points a, b (b is at arclength ds from a on a's
    hyperplane).  Returns [(sigma, kind, Point, reason)] sorted by sigma."""
    cache: dict[float, Point] = {0.0: a, ds: b}

    def point_at(sig: float) -> Point:
        if sig not in cache:
            guess = a.X + (sig / ds) * (b.X - a.X)
            try:
                cache[sig] = _correct(problem, guess, a.X, a.t, sig, settings, a.s + sig)
            except _Fail as exc:
                raise RuntimeError(f"re-correction failed: {exc.reason}") from None
        return cache[sig]

    def param_fn(value):
        return lambda sig: point_at(sig).p - value

    checks = []   # (kind, g(sig), reason)
    for k in SMOOTH_TESTS:
        if np.sign(a.tests[k]) != np.sign(b.tests[k]):
            checks.append((k, (lambda sig, k=k: point_at(sig).tests[k]), _MEANING[k]))
    for bd in problem.boundaries:
        if np.sign(a.tests[bd.name]) != np.sign(b.tests[bd.name]):
            checks.append((bd.name, (lambda sig, k=bd.name: point_at(sig).tests[k]),
                           f"{bd.name}: boundary function crosses 0 "
                           f"({a.tests[bd.name]:.3g} -> {b.tests[bd.name]:.3g})"))
    limits = [("target", settings.target)] if settings.target is not None else []
    limits += [("bound", v) for v in settings.bounds if math.isfinite(v)]
    for name, v in limits:
        if np.sign(a.p - v) != np.sign(b.p - v):
            checks.append(("end", param_fn(v), f"parameter reached the {name} "
                                               f"{problem.param_name}={v:.10g}"))
    found = []
    for kind, g, reason in checks:
        z = locate_zero(g, 0.0, ds, xtol=settings.event_xtol)
        if not z.success:
            found.append((ds, kind, None, f"{reason}; not located: {z.reason}"))
            continue
        pt = point_at(z.sigma)
        if kind == "fold" and np.sign(a.t[-1]) == np.sign(b.t[-1]):
            kind, reason = "branch_point", _MEANING["branch_point"]
        if kind == "neimark_sacker" and not is_neimark_sacker(pt.nontrivial):
            continue      # neutral saddle (lambda_i lambda_j = 1, both real): not a bifurcation
        if kind in problem_boundary_names(problem):
            scale = max(abs(a.tests[kind]), abs(b.tests[kind]))
            if abs(pt.tests[kind]) > 1e-6 * max(scale, 1.0):
                continue  # a jump of the boundary function, not a crossing
        found.append((z.sigma, kind, pt, f"{reason}; {z.reason}"))
    found.sort(key=lambda f: f[0])
    return found


def problem_boundary_names(problem) -> set[str]:
    return {b.name for b in problem.boundaries}


def _locate_loss(problem, cur: Point, sig_fail: float, status: str, settings):
    """A boundary whose ``failure_status`` ended the branch, located between cur and
    the failed trial at arclength sig_fail (failures count as -1)."""
    for bd in problem.boundaries:
        if bd.failure_status != status:
            continue
        guess_dir = cur.t

        def g(sig, bd=bd):
            if sig == 0.0:
                return cur.tests[bd.name]
            try:
                pt = _correct(problem, cur.X + sig * guess_dir, cur.X, cur.t, sig, settings,
                              cur.s + sig)
            except _Fail as exc:
                if exc.status == status:
                    return -1.0
                raise RuntimeError(exc.reason) from None
            return pt.tests[bd.name]

        z = locate_zero(g, 0.0, sig_fail, xtol=settings.event_xtol)
        if z.success:
            try:
                pt = _correct(problem, cur.X + z.sigma * guess_dir, cur.X, cur.t, z.sigma,
                              settings, cur.s + z.sigma)
            except _Fail:
                pt = None
            return bd.name, pt, z
    return None


# ---------------------------------------------------------------- driver

def follow_branch(problem: BranchProblem, start: Point, t0: np.ndarray, settings: BranchSettings,
                  branch_id: int = 0, direction: int = 1):
    """Follow one direction from ``start`` (its tangent t0).  Returns (points, events)
    as records; the start point itself is not included."""
    points, events = [], []
    cur = start
    cur.t = t0
    ds = settings.ds0
    last_status, last_reason = "", ""
    n_pts = 0
    while True:
        if n_pts >= settings.max_points:
            events.append(_event(problem, "end", cur, branch_id, direction,
                                 f"max_points={settings.max_points} reached"))
            break
        X_pred = cur.X + ds * cur.t
        end = _limit_crossed(problem, cur, X_pred, ds, settings)
        if end is not None:
            pt, reason = end
            sig_b = float(cur.t @ (pt.X - cur.X))
            if sig_b > 0:
                for sig, kind, ept, ereason in _locate_events(problem, cur, pt, sig_b, settings,
                                                              branch_id, direction):
                    if kind == "end":
                        continue
                    if ept is None:
                        events.append(_event(problem, kind, None, branch_id, direction, ereason,
                                             located=False, fallback=pt))
                        continue
                    events.append(_event(problem, kind, ept, branch_id, direction, ereason))
                    points.append(_record(problem, ept, branch_id, kind, direction))
            events.append(_event(problem, "end", pt, branch_id, direction, reason))
            points.append(_record(problem, pt, branch_id, "end", direction))
            break
        try:
            new = _correct(problem, X_pred, cur.X, cur.t, ds, settings, cur.s + ds)
            dist = float(np.linalg.norm(new.X - X_pred))
            new.t = _tangent(new, cur.t)
            angle = float(np.arccos(np.clip(new.t @ cur.t, -1.0, 1.0)))
            if dist > settings.max_corrector_distance * ds:
                raise _Fail("branch_jump", f"corrector moved {dist:.3g} from the prediction "
                                           f"(step {ds:.3g}): possible branch jump")
            if angle > settings.max_angle:
                raise _Fail("branch_jump", f"tangent turned {angle:.3g} rad in one step")
        except (_Fail, np.linalg.LinAlgError) as exc:
            last_status = getattr(exc, "status", "not_converged")
            last_reason = getattr(exc, "reason", str(exc))
            if ds * 0.5 < settings.ds_min:
                loss = _locate_loss(problem, cur, ds, last_status, settings)
                if loss is not None and loss[1] is not None:
                    name, pt, z = loss
                    rec = _event(problem, name, pt, branch_id, direction,
                                 f"{name} where the step map starts to fail ({last_status}); "
                                 f"{z.reason}")
                    events.append(rec)
                    points.append(_record(problem, pt, branch_id, name, direction))
                    cur = pt
                events.append(_event(problem, "lost", cur, branch_id, direction,
                                     f"no gait one step ({ds:.2g}) further: [{last_status}] "
                                     f"{last_reason}"))
                break
            ds *= 0.5
            continue
        stop = False
        for sig, kind, pt, reason in _locate_events(problem, cur, new, ds, settings, branch_id,
                                                    direction):
            if pt is not None and _duplicate(events, kind, direction * pt.s, settings):
                continue      # the same zero seen again from the next interval (noise sign)
            if pt is None:
                events.append(_event(problem, kind, None, branch_id, direction, reason,
                                     located=False, fallback=new))
                continue
            events.append(_event(problem, kind, pt, branch_id, direction, reason))
            points.append(_record(problem, pt, branch_id, kind, direction))
            if kind == "end":
                stop = True
                break
        if stop:
            break
        points.append(_record(problem, new, branch_id, "regular", direction))
        n_pts += 1
        if new.iterations <= 3:
            ds = min(ds * settings.growth, settings.ds_max)
        cur = new
    return points, events


def _limits(settings):
    out = [("target", settings.target)] if settings.target is not None else []
    return out + [("bound", v) for v in settings.bounds if math.isfinite(v)]


def _limit_crossed(problem, cur: Point, X_pred, ds, settings):
    """When the predictor steps over a target or bound (where the model may be
    invalid, e.g. W < 0), the point *on* the limit: corrected with p fixed there.
    Returns (point, reason) or None (no crossing, or no point there within the
    branch-jump guard: the normal step then proceeds)."""
    for name, v in _limits(settings):
        if (cur.p - v) * (X_pred[-1] - v) >= 0 or cur.p == v:
            continue
        frac = (v - cur.p) / (X_pred[-1] - cur.p)
        e_p = np.zeros_like(cur.X)
        e_p[-1] = 1.0
        guess = cur.X + frac * (X_pred - cur.X)
        try:
            pt = _correct(problem, guess, np.zeros_like(cur.X), e_p, v, settings, cur.s)
            pt.t = _tangent(pt, cur.t)
        except (_Fail, np.linalg.LinAlgError):
            return None
        dist = float(np.linalg.norm(pt.X - guess))
        if dist > settings.max_corrector_distance * ds:
            return None
        pt.s = cur.s + float(np.linalg.norm(pt.X - cur.X))
        return pt, f"parameter reached the {name} {problem.param_name}={v:.10g}"
    return None


def _duplicate(events, kind, arclength, settings) -> bool:
    """A zero already located at (practically) this arclength: a point lying on the
    zero to rounding makes the next interval show a spurious sign change."""
    return any(e["type"] == kind and e["located"]
               and abs(e["arclength"] - arclength) < 1e3 * settings.event_xtol + 1e-10
               for e in events[-6:])


def _seed(problem: BranchProblem, x0, p0: float, settings: BranchSettings) -> Point:
    X0 = np.concatenate([np.asarray(x0, float), [float(p0)]])
    e_p = np.zeros(problem.n_state + 1)
    e_p[-1] = 1.0
    return _correct(problem, X0, X0, e_p, 0.0, settings, 0.0)


def continue_branch(problem: BranchProblem, x0, p0: float,
                    settings: BranchSettings | None = None) -> BranchResult:
    """The fixed-point branch through the gait near x0 at parameter p0, both directions
    (``settings.directions``), and, if ``settings.follow_period_doubling``, the
    period-2 branches born at its period-doubling points.  Never raises for a lost
    branch: a seed that does not converge gives a single ``lost`` event."""
    settings = settings or BranchSettings()
    try:
        seed = _seed(problem, x0, p0, settings)
    except _Fail as exc:
        return BranchResult([], [{"type": "lost", "param": problem.param_name, "value": p0,
                                  "eigenvalue": [float("nan")] * 2, "angle": None,
                                  "state": [float(v) for v in np.asarray(x0, float)],
                                  "period": float("nan"), "arclength": 0.0, "branch_id": 0,
                                  "steps_per_period": problem.steps_per_period,
                                  "located": False,
                                  "reason": f"no gait at the seed: [{exc.status}] {exc.reason}"}],
                            problem.param_name)
    points = [_record(problem, seed, 0, "seed", 1)]
    events = []
    for d in settings.directions:
        start = dataclasses.replace(seed)
        t0 = _initial_tangent(seed, d)
        pts, evs = follow_branch(problem, start, t0, settings, 0, d)
        points += pts
        events += evs
    if settings.follow_period_doubling and problem.steps_per_period == 1:
        next_id = 1
        for e in [e for e in events if e["type"] == "period_doubling" and e["located"]]:
            res = switch_period_doubling(problem, e, settings, next_id)
            points += res.points
            events += res.events
            next_id += 1
    points.sort(key=lambda r: (r["branch_id"], r["arclength"]))
    return BranchResult(points, events, problem.param_name)


def period_two_problem(problem: BranchProblem) -> BranchProblem:
    """The same family with P replaced by P o P (fixed points: period-2 gaits)."""
    make = problem.make_model
    return dataclasses.replace(problem, make_model=lambda p: Iterated(make(p), 2),
                               steps_per_period=2 * problem.steps_per_period)


def switch_period_doubling(problem: BranchProblem, event: dict, settings: BranchSettings,
                           branch_id: int) -> BranchResult:
    """Branch switching at a located period-doubling point (x*, p*): the real
    eigenvector v of J(x*) for lambda = -1 is an eigenvector of J^2 for +1, along
    which the period-2 branch of P o P leaves (a pitchfork of P o P).  The seed is
    corrected on the hyperplane v . (x - x*) = eps (eps = ``period_doubling_offset``),
    checked to be no fixed point of P (|P(x) - x| > ``period_two_min_distance``), and
    followed away from the period-1 branch."""
    p2 = period_two_problem(problem)
    xs, ps = np.asarray(event["state"], float), float(event["value"])
    n = problem.n_state
    lost = {"type": "lost", "param": problem.param_name, "value": ps,
            "eigenvalue": event["eigenvalue"], "angle": None, "state": event["state"],
            "period": float("nan"), "arclength": 0.0, "branch_id": branch_id,
            "steps_per_period": p2.steps_per_period, "located": False}
    try:
        r = _model(problem, ps).step_jacobian(xs, ground_tol=np.inf)
        if not r.success:
            raise _Fail(r.status, r.reason)
        w, V = np.linalg.eig(r.jacobian)
        k = int(np.argmin(np.abs(w + 1.0)))
        v = np.real(V[:, k])
        v /= np.linalg.norm(v)
        t = np.concatenate([v, [0.0]])
        X_star = np.concatenate([xs, [ps]])
        eps = settings.period_doubling_offset
        seed = _correct(p2, X_star + eps * t, X_star, t, eps, settings, 0.0)
        gap = float(np.max(np.abs(np.asarray(_model(problem, seed.p).step(
            seed.x, ground_tol=np.inf).state) - seed.x)))
        if not gap > settings.period_two_min_distance:
            raise _Fail("no_period_two", f"switching landed on a period-1 gait (|P(x)-x| = "
                                         f"{gap:.2g})")
        t0 = _tangent(seed, t)
    except (_Fail, np.linalg.LinAlgError) as exc:
        lost["reason"] = f"period-2 branch switching failed: {getattr(exc, 'reason', exc)}"
        return BranchResult([], [lost], problem.param_name)
    pts = [_record(p2, seed, branch_id, "seed", 1)]
    s2 = dataclasses.replace(settings, directions=(1,), target=settings.target)
    more, evs = follow_branch(p2, seed, t0, s2, branch_id, 1)
    return BranchResult(pts + more, evs, problem.param_name)
