"""Two-parameter curves of located boundaries (fold, period doubling, Neimark-Sacker,
grazing, liftoff, ...): where an event of one kind sits as a second parameter moves.

Method (a *moving bracket*, not the augmented system): the curve is parametrized
by the second parameter q.  At each new q_k the branch in the first parameter p is
picked up next to the previous curve point (x_{k-1}, p_{k-1}): a fixed point is
corrected on the hyperplane through that point normal to its branch tangent
(transversal to the branch even at a fold), then the branch is followed a few
steps each way and the event is located on it exactly as on any branch
(:mod:`passivewalk.solvers.bifurcation`: Brent's method on the test function of
re-corrected points, 1e-13 in arclength).  Every curve point is thus a located
event of the one-parameter problem at q_k, with the same accuracy, and all event
kinds (smooth or not) share one code path.  Limitation: q must increase
monotonically along the curve (a curve turning back in q ends it, with a reason);
the augmented system (fixed point + test function = 0 in (x, p, q)) would pass
such turns but needs second derivatives of P.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import numpy as np

from passivewalk.infra import progress
from passivewalk.solvers.branch import (BranchProblem, BranchSettings, _correct, _Fail,
                                        _tangent, follow_branch)

__all__ = ["BoundaryCurve", "follow_boundary"]


@dataclass(frozen=True)
class BoundaryCurve:
    """points : one event record per q (see branch events) plus ``q`` and ``q_name``;
    status "ok" (every q reached) or "lost"; reason : why it ended."""

    kind: str
    q_name: str
    points: list
    status: str
    reason: str


def _pick(events, kind, p_prev):
    cands = [e for e in events if e["type"] == kind and e["located"]]
    if not cands:
        return None
    return min(cands, key=lambda e: abs(e["value"] - p_prev))


def follow_boundary(make_problem: Callable[[float], BranchProblem], kind: str, event: dict,
                    q_values, *, q_name: str = "q", settings: BranchSettings | None = None,
                    search_points: int = 3, max_jump: float | None = None) -> BoundaryCurve:
    """Follow the event ``event`` (a located event record of ``kind`` on the branch of
    ``make_problem(q_values[0])``) through the values ``q_values`` (monotonic, the
    first being the event's own q).

    make_problem(q) : the one-parameter problem (free parameter p) at q.
    search_points : branch steps tried each way from the picked-up point.
    max_jump : largest accepted change of p between neighbouring curve points
        (default: 10 x the largest change so far, at least 0.05).
    """
    settings = settings or BranchSettings()
    local = dataclasses.replace(settings, max_points=search_points, target=None,
                                follow_period_doubling=False, count_points=False)
    q_values = [float(q) for q in q_values]
    rec = dict(event, q=q_values[0], q_name=q_name)
    points = [rec]
    prev = event
    biggest = 0.0
    last_dir = 1
    for q in q_values[1:]:
        problem = make_problem(q)
        X_prev = np.concatenate([np.asarray(prev["state"], float), [float(prev["value"])]])
        t_prev = np.asarray(prev["tangent"], float)
        try:
            seed = _correct(problem, X_prev, X_prev, t_prev, 0.0, local, 0.0)
            t_seed = _tangent(seed, t_prev)
        except (_Fail, np.linalg.LinAlgError) as exc:
            return BoundaryCurve(kind, q_name, points, "lost",
                                 f"no gait next to the boundary at {q_name}={q:.10g}: "
                                 f"{getattr(exc, 'reason', exc)}")
        found = None
        # One step each way first (the last successful direction first), then longer.
        for d, n in ((last_dir, 1), (-last_dir, 1), (last_dir, search_points),
                     (-last_dir, search_points)):
            start = dataclasses.replace(seed)
            _, evs = follow_branch(problem, start, d * t_seed,
                                   dataclasses.replace(local, max_points=n), 0, d)
            found = _pick(evs, kind, float(prev["value"]))
            if found is not None:
                last_dir = d
                break
        limit = max_jump if max_jump is not None else max(0.05, 10 * biggest)
        if found is None or abs(found["value"] - prev["value"]) > limit:
            why = "not found" if found is None else \
                f"found {abs(found['value'] - prev['value']):.3g} away (limit {limit:.3g})"
            return BoundaryCurve(kind, q_name, points, "lost",
                                 f"{kind} {why} near {event['param']}={prev['value']:.10g} at "
                                 f"{q_name}={q:.10g}: the curve may turn back in {q_name}, "
                                 f"end, or change kind")
        biggest = max(biggest, abs(found["value"] - prev["value"]))
        points.append(dict(found, q=q, q_name=q_name))
        progress.tick()             # one located boundary point
        prev = found
    return BoundaryCurve(kind, q_name, points, "ok", f"{len(points)} points")
