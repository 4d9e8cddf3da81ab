"""Branch and boundary jobs: a branch's points and events, a boundary curve, as Parquet.

Failures are data: a branch that cannot be started (no seed gait) or computed is
written as an empty points table and one ``lost`` event with the reason; a
boundary half that ends early is a row with ``status = "lost"`` and its reason.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import pandas as pd

from passivewalk import __version__
from passivewalk.infra import progress
from passivewalk.analyses.branches import (STATE_NAMES, events_table, points_table, run_branch,
                                           walker_boundary)
from passivewalk.jobs._common import as_study, job, job_fingerprint, log, write_frame
from passivewalk.solvers.branchcore import BranchSettings
from passivewalk.solvers.stepmap import Options
from passivewalk.study.branches import BoundarySpec, BranchSpec
from passivewalk.study.dataset import FORMAT_VERSION, git_info

__all__ = ["CODE", "run_branch_job", "run_boundary", "branch_metadata", "boundary_frame"]

#: Fingerprint of this module's code (``code_hash`` of the files it writes).
CODE = job_fingerprint(__name__)


def branch_metadata(kind: str, spec: Mapping[str, Any], config_hash: str,
                    **extra: Any) -> dict[str, Any]:
    """Provenance of a branch or boundary file (no timestamps)."""
    md = {"format": "passivewalk-gaits", "format_version": FORMAT_VERSION, "kind": kind,
          "config_hash": config_hash, "spec": dict(spec), "package_version": __version__,
          "code_hash": CODE}
    md.update(extra)
    md.update(git_info())
    return md


def _lost_event(param: str, value: float, reason: str) -> dict:
    e = {"type": "lost", "param": param, "value": value, "eigenvalue": [math.nan, math.nan],
         "angle": None, "state": [math.nan] * len(STATE_NAMES), "period": math.nan,
         "branch_id": 0, "steps_per_period": 1, "arclength": 0.0, "located": False,
         "reason": reason}
    return e


@job
def run_branch_job(spec: Mapping[str, Any], points_out: str, events_out: str, *,
                   threads: int = 1) -> None:
    """Branch job: :func:`passivewalk.analyses.branches.run_branch` of a branch spec;
    points (:func:`points_table`) and events (:func:`events_table`) as Parquet.  An
    exception of the numerics becomes a ``lost`` event with its reason."""
    b = BranchSpec.from_dict(spec)
    # at most max_points per direction and per period-2 branch (one direction each)
    bs = BranchSettings()
    tracker = progress.track(b.max_points * (len(bs.directions) + bs.period_two_max_branches),
                             log, label=f"branch {b.name} (regular points, at most)")
    try:
        points, events = run_branch(b.run_spec())
    except Exception as exc:  # failures are data
        log.exception("branch %s failed", b.name)
        points, events = [], [_lost_event(b.param, b.seed_value, f"{type(exc).__name__}: {exc}")]
    finally:
        tracker.finish()
    counts = pd.Series([e["type"] for e in events]).value_counts().to_dict() if events else {}
    log.info("branch %s along %s: %d points, events %s", b.name, b.param, len(points), counts)
    md = branch_metadata("branch_points", b.to_dict(), b.config_hash, n_points=len(points),
                         n_events=len(events))
    pts = points_table(points)
    if not len(pts):
        pts = pd.DataFrame({"param_name": pd.Series([], dtype=str),
                            "param_value": pd.Series([], dtype=float)})
    write_frame(pts, md, points_out)
    write_frame(events_table(events), dict(md, kind="branch_events"), events_out)


def boundary_frame(spec: BoundarySpec, halves: list[tuple[str, Any]]) -> pd.DataFrame:
    """Rows of a boundary curve: every curve point of each half (``status = "ok"``),
    then, for a half that ended early, one ``lost`` row with its reason and the q it
    stopped at.  Columns: ``kind``, ``half`` ("up"/"down"), ``q_name``, ``q``,
    ``param``, ``value`` (the boundary's value of param at q), ``status``,
    ``reason``, and the event's eigenvalue, angle, period and state."""
    rows = []
    for half, curve in halves:
        pts = list(curve.points) if curve is not None else []
        if pts:
            df = events_table(pts)
            df["q"] = [float(p["q"]) for p in pts]
            # the seed's event appears in both halves: keep it once (in "up")
            if half == "down" and any(h == "up" and c is not None and c.points
                                      for h, c in halves):
                df = df.iloc[1:]
            df["half"], df["status"] = half, "ok"
            rows.append(df)
        if curve is None or curve.status != "ok":
            reason = curve.reason if curve is not None else "not computed"
            q_last = float(pts[-1]["q"]) if pts else math.nan
            rows.append(pd.DataFrame([{"half": half, "status": "lost", "reason": reason,
                                       "q": q_last, "value": math.nan}]))
    df = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(
        [{"half": "up", "status": "lost", "reason": "no q values", "q": math.nan,
          "value": math.nan}])
    df["kind"], df["q_name"], df["param"] = spec.kind, spec.q, spec.param
    df["located"] = df.get("located", pd.Series(False, index=df.index)).fillna(False).astype(bool)
    df = df.drop(columns=[c for c in ("type",) if c in df])
    front = ["kind", "half", "status", "q_name", "q", "param", "value", "reason"]
    return df[front + [c for c in df.columns if c not in front]]


@job
def run_boundary(spec: Mapping[str, Any], study_spec: Mapping[str, Any], output: str, *,
                 threads: int = 1) -> None:
    """Boundary job: :func:`passivewalk.analyses.branches.walker_boundary` of a boundary
    spec from the grid study's seed, through the q values of the box above and below
    the seed's q; one Parquet table (:func:`boundary_frame`)."""
    b = BoundarySpec.from_dict(spec)
    study = as_study(study_spec)
    seed = study.seed
    q0 = float(seed.parameters().as_dict()[b.q])
    opts = Options(rtol=study.solver.rtol, atol=study.solver.atol, allow_scuff=True)
    halves = []
    paths = b.q_paths(q0)
    # a path's first point is the event located on the seed's branch, then one per q
    tracker = progress.track(sum(max(len(p) - 1, 0) for p in paths), log,
                             label=f"boundary {b.name} (points)")
    for path in paths:
        half = "up" if path[-1] > q0 else "down"
        try:
            curve = walker_boundary(b.kind, b.param, b.q, path, seed.preset, dict(seed.changes),
                                    direction=b.direction or None, options=opts,
                                    max_points=b.max_points)
        except Exception as exc:  # failures are data
            log.exception("boundary %s (%s) failed", b.name, half)
            from passivewalk.solvers.boundary import BoundaryCurve
            curve = BoundaryCurve(b.kind, b.q, [], "lost", f"{type(exc).__name__}: {exc}")
        log.info("boundary %s %s: %d points, %s (%s)", b.name, half, len(curve.points),
                 curve.status, curve.reason)
        halves.append((half, curve))
    tracker.finish()
    frame = boundary_frame(b, halves)
    md = branch_metadata("boundary", b.to_dict(), b.config_hash, study=study.name,
                         study_config_hash=study.config_hash,
                         halves=[{"half": h, "status": c.status, "reason": c.reason,
                                  "n_points": len(c.points)} for h, c in halves])
    write_frame(frame, md, output)
