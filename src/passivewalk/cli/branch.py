"""``passivewalk branch``: a branch of gaits along one parameter with its events.

Kept apart from cli/main.py (which only registers it): the parser lines and the command.
"""

from __future__ import annotations

import json
import math
import sys

from passivewalk.cli.args import (UsageError, add_model_args, changes as parse_changes,
                                  jsonable)

__all__ = ["register", "cmd_branch"]


def register(sub) -> None:
    """Add the ``branch`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser("branch", help="follow the gait along one parameter (both directions, "
                                      "through folds) and locate where and how stability is lost")
    add_model_args(p)
    p.add_argument("--param", required=True, help="the free parameter (one of the 13)")
    p.add_argument("--to", type=float, default=None,
                   help="continue only toward this value and stop there")
    p.add_argument("--max-points", type=int, default=200,
                   help="largest number of points per direction (default 200)")
    p.add_argument("--ds-max", type=float, default=0.05, help="largest arclength step")
    p.add_argument("--no-period-two", action="store_true",
                   help="do not follow period-2 gaits from period-doubling points")
    p.add_argument("--plot", metavar="STEM", default=None,
                   help="also write STEM.png/.svg (bifurcation diagram) and "
                        "STEM_eigenvalues.png/.svg (eigenvalue path)")
    p.set_defaults(func=cmd_branch)


def cmd_branch(args) -> int:
    from passivewalk.analyses.branches import walker_branch
    from passivewalk.model.parameters import PARAM_NAMES, get_preset
    from passivewalk.solvers.branch import BranchSettings
    from passivewalk.solvers.stepmap import Options

    if args.param not in PARAM_NAMES:
        raise UsageError(f"--param: unknown parameter {args.param!r}; known: "
                         f"{', '.join(PARAM_NAMES)}")
    if args.max_points < 1:
        raise UsageError("--max-points must be >= 1")
    changes = parse_changes(args.set)
    try:
        options = Options(rtol=args.rtol, atol=args.atol, allow_scuff=True)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    from passivewalk.analyses.branches import PARAM_BOUNDS
    kw = {"bounds": PARAM_BOUNDS.get(args.param, (-math.inf, math.inf))}
    if args.to is not None:
        p0 = changes.get(args.param, getattr(get_preset(args.preset).params, args.param))
        if args.to == p0:
            raise UsageError(f"--to equals the starting value {args.param}={p0}")
        kw.update(target=args.to, directions=(1 if args.to > p0 else -1,))
    try:
        settings = BranchSettings(max_points=args.max_points, ds_max=args.ds_max,
                                  ds0=min(0.01, args.ds_max),
                                  follow_period_doubling=not args.no_period_two, **kw)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    res = walker_branch(args.param, args.preset, changes, options=options, settings=settings)
    keys = ("type", "param", "value", "eigenvalue", "angle", "state", "period", "branch_id",
            "steps_per_period", "arclength", "located", "reason")
    events = [{k: e.get(k) for k in keys} for e in res.events]
    if args.plot:
        from passivewalk.presentation.bifurcation import plot_bifurcation, plot_eigenvalue_path
        title = f"{args.preset}" + (f" ({', '.join(args.set)})" if args.set else "")
        written = plot_bifurcation(res.points, res.events, args.plot, title=title)
        written += plot_eigenvalue_path(res.points, res.events, f"{args.plot}_eigenvalues",
                                        title=title)
        for w in written:
            print(w, file=sys.stderr)
    if args.json:
        print(json.dumps(jsonable({"points": res.points, "events": events})))
    else:
        pts = res.points
        print(f"{len(pts)} points along {args.param} "
              f"({len({p['branch_id'] for p in pts})} branch(es)); events:")
        print(f"  {'type':17s} {'branch':>6s} {'value':>16s} {'eigenvalue':>26s} {'angle':>9s}")
        for e in sorted(events, key=lambda e: (e["branch_id"], e["arclength"])):
            lam = e["eigenvalue"]
            ang = f"{e['angle']:.6f}" if e["angle"] is not None else ""
            print(f"  {e['type']:17s} {e['branch_id']:6d} {e['value']:16.10f} "
                  f"{lam[0]:+12.9f}{lam[1]:+12.9f}i {ang:>9s}")
            if e["type"] in ("lost", "end"):
                print(f"      {e['reason']}")
    ok = any(p["point_type"] == "seed" for p in res.points)
    if not ok:
        print(f"passivewalk: no gait at the seed: {res.events[0]['reason']}", file=sys.stderr)
    return 0 if ok else 1
