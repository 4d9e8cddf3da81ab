"""Branches of fixed points: the continuation driver, event location along a branch,
and switching to period-2 gaits at period doubling.

The corrector, tangents, types and records live in
:mod:`passivewalk.solvers.branchcore` (its docstring states the method: predictor,
Newton corrector on the pseudo-arclength hyperplane, P_p by central differences,
the branch-jump guards and the step control); the test functions in
:mod:`passivewalk.solvers.bifurcation`.  Names are re-exported here.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from passivewalk.infra import progress
from passivewalk.solvers.bifurcation import SMOOTH_TESTS, is_neimark_sacker, locate_zero
from passivewalk.solvers.branchcore import (Boundary, BranchProblem, BranchResult,  # noqa: F401
                                            BranchSettings, Iterated, MapResult, Point, _correct,
                                            _event, _Fail, _initial_tangent, _model, _record,
                                            _tangent)

__all__ = ["MapResult", "Iterated", "Boundary", "BranchProblem", "BranchSettings",
           "BranchResult", "Point", "continue_branch", "follow_branch",
           "switch_period_doubling", "period_two_problem"]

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
    for name, v in _limits(settings):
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
        if kind in {bd.name for bd in problem.boundaries}:
            scale = max(abs(a.tests[kind]), abs(b.tests[kind]))
            if abs(pt.tests[kind]) > 1e-6 * max(scale, 1.0):
                continue  # a jump of the boundary function, not a crossing
        found.append((z.sigma, kind, pt, f"{reason}; {z.reason}"))
    found.sort(key=lambda f: f[0])
    return found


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

    def add(kind, pt, reason, fallback=None):
        """Event ``kind`` at ``pt`` with its point; not located (pt None): the event
        alone, reported at ``fallback``."""
        if pt is None:
            events.append(_event(problem, kind, None, branch_id, direction, reason,
                                 located=False, fallback=fallback))
            return
        events.append(_event(problem, kind, pt, branch_id, direction, reason))
        points.append(_record(problem, pt, branch_id, kind, direction))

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
                    if kind != "end":
                        add(kind, ept, ereason, fallback=pt)
            add("end", pt, reason)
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
                    add(name, pt, f"{name} where the step map starts to fail ({last_status}); "
                                  f"{z.reason}")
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
            add(kind, pt, reason, fallback=new)
            if pt is None:
                continue
            if kind == "end":
                stop = True
                break
            why = problem.stop(cur, pt) if problem.stop is not None else None
            if why is not None:          # e.g. a period-2 branch at a period-1 gait
                events.append(_event(problem, "end", pt, branch_id, direction, why))
                stop = True
                break
        if stop:
            break
        why = problem.stop(cur, new) if problem.stop is not None else None
        if why is not None:
            add("end", new, why)
            break
        points.append(_record(problem, new, branch_id, "regular", direction))
        n_pts += 1
        if settings.count_points:
            progress.tick()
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
        pds = sorted([e for e in events if e["type"] == "period_doubling" and e["located"]],
                     key=lambda e: abs(e["arclength"]))
        for e in pds[:settings.period_two_max_branches]:
            res = switch_period_doubling(problem, e, settings, next_id, pds)
            points += res.points
            events += res.events
            next_id += 1
    points.sort(key=lambda r: (r["branch_id"], r["arclength"]))
    return BranchResult(points, events, problem.param_name)


def period_two_problem(problem: BranchProblem, min_distance: float = 1e-7,
                       origins: list | None = None, radius: float = 1e-2) -> BranchProblem:
    """The same family with P replaced by P o P (fixed points: period-2 gaits).

    Its branch ends (a) at a period-1 gait (|P(x) - x| < ``min_distance``), or (b)
    when a step passes within ``radius`` (plus 5 % of the step) of one of
    ``origins``, the period-doubling points (x*, p*) of the period-1 branch: there
    the period-2 branch meets the period-1 branch (a pitchfork of P o P, where the
    parameter turns back without a fold) and would trace the same orbits again with
    the two steps swapped.  Points within 10 ``radius`` of arclength from the start
    are not checked (the branch starts next to its own origin)."""
    make = problem.make_model

    def stop(prev, pt) -> str | None:
        r = make(pt.p).step(pt.x, ground_tol=np.inf)
        if r.success:
            gap = float(np.max(np.abs(np.asarray(r.state, float) - pt.x)))
            if gap < min_distance:
                return (f"period-2 branch rejoined a period-1 gait (|P(x) - x| = {gap:.2g}) "
                        f"at {problem.param_name}={pt.p:.10g}")
        for origin in (origins or []) if pt.s > 10 * radius else []:
            a, b = prev.X, pt.X
            seg = b - a
            u = float(np.clip((origin - a) @ seg / max(seg @ seg, 1e-300), 0.0, 1.0))
            d = float(np.linalg.norm(a + u * seg - origin))
            if d < radius + 0.05 * float(np.linalg.norm(seg)):
                return (f"period-2 branch reached the period-1 branch at its period-doubling "
                        f"point {problem.param_name}={origin[-1]:.10g} (distance {d:.2g})")
        return None

    return dataclasses.replace(problem, make_model=lambda p: Iterated(make(p), 2),
                               steps_per_period=2 * problem.steps_per_period, stop=stop)


def switch_period_doubling(problem: BranchProblem, event: dict, settings: BranchSettings,
                           branch_id: int, all_pd: list | None = None) -> BranchResult:
    """Branch switching at a located period-doubling point (x*, p*): the real
    eigenvector v of J(x*) for lambda = -1 is an eigenvector of J^2 for +1, along
    which the period-2 branch of P o P leaves (a pitchfork of P o P).  The seed is
    corrected on the hyperplane v . (x - x*) = eps (eps = ``period_doubling_offset``),
    checked to be no fixed point of P (|P(x) - x| > ``period_two_min_distance``), and
    followed away from the period-1 branch."""
    xs, ps = np.asarray(event["state"], float), float(event["value"])
    origins = [np.concatenate([np.asarray(e["state"], float), [float(e["value"])]])
               for e in (all_pd or [event])]
    p2 = period_two_problem(problem, settings.period_two_min_distance, origins=origins,
                            radius=10 * settings.period_doubling_offset)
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
