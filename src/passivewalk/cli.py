"""Command-line interface: ``passivewalk <command> [options]`` (also ``python -m passivewalk``).

Bad input (unknown parameter, malformed state, invalid parameters) prints one
line on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings

import numpy as np

from .parameters import PARAM_NAMES, ParameterError, ParameterWarning, get_preset, parse_assignment

STATE_NAMES = ("phi", "psi", "theta_st", "theta_sw", "dphi", "dpsi", "dtheta_st", "dtheta_sw")


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


def _changes(sets: list[str]) -> dict[str, float]:
    out = {}
    for text in sets or []:
        name, value = parse_assignment(text)
        out[name] = value
    return out


def _parse_state(text: str) -> np.ndarray:
    parts = [t for t in text.replace(" ", "").split(",") if t != ""]
    if len(parts) != 8:
        raise UsageError(f"--state needs 8 comma-separated numbers ({', '.join(STATE_NAMES)}), "
                         f"got {len(parts)}")
    try:
        x = np.array([float(t) for t in parts])
    except ValueError:
        raise UsageError(f"--state: not a number in {text!r}") from None
    if not np.all(np.isfinite(x)):
        raise UsageError("--state: values must be finite")
    return x


def _options(args):
    from .stepmap import Options
    try:
        return Options(rtol=args.rtol, atol=args.atol)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _add_model_args(p, state=False):
    p.add_argument("--preset", default="coleman2001", help="published gait to start from")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help=f"change a parameter (repeatable); names: {', '.join(PARAM_NAMES)}")
    p.add_argument("--rtol", type=float, default=1e-12, help="integration rtol (default 1e-12)")
    p.add_argument("--atol", type=float, default=1e-12, help="integration atol (default 1e-12)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def cmd_fixed_point(args) -> int:
    from .gait import gait_to_dict, solve_gait
    sol = solve_gait(args.preset, _changes(args.set), options=_options(args),
                     jacobian=args.jacobian, fd_step=args.fd_step,
                     progress=(lambda s: print(f"continuation s={s:.3f}", file=sys.stderr))
                     if args.progress else None)
    d = gait_to_dict(sol)
    if args.json:
        print(json.dumps(d))
    else:
        print(f"status: {d['status']} ({d['reason']})")
        if d["state"] is not None:
            for n, v in zip(STATE_NAMES, d["state"]):
                print(f"  {n:10s} {v: .10f}")
            print(f"  period     {d['period']:.10f}")
            print(f"  max|lambda| {d['max_abs_eigenvalue']:.10f}  (Jacobian: {d['jacobian_method']})")
            print(f"  stable     {d['stable']}   min clearance {d['min_clearance']:.6g}   "
                  f"min normal force {d['min_normal_force']:.6g}   residual {d['residual']:.2e}")
            print("  eigenvalues:")
            for re, im in d["eigenvalues"]:
                print(f"    {re: .10f} {im:+.10f}i   |{np.hypot(re, im):.10f}|")
    return 0 if d["status"] == "ok" else 1


def cmd_step(args) -> int:
    from .gait import solve_gait  # noqa: F401  (parameters validated the same way)
    from .stepmap import Walker
    pre = get_preset(args.preset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        params = pre.params.replace(**_changes(args.set))
    x = _parse_state(args.state) if args.state else np.array(pre.state)
    r = Walker(params, _options(args)).step(x)
    d = {
        "state": [float(v) if np.isfinite(v) else None for v in r.state],
        "period": r.period if np.isfinite(r.period) else None,
        "min_clearance": r.min_clearance if np.isfinite(r.min_clearance) else None,
        "min_normal_force": r.min_normal_force if np.isfinite(r.min_normal_force) else None,
        "status": r.status,
        "reason": r.reason,
        "nfev": r.nfev,
    }
    if args.json:
        print(json.dumps(d))
    else:
        print(f"status: {r.status} ({r.reason})")
        for n, v in zip(STATE_NAMES, r.state):
            print(f"  {n:10s} {v: .10f}")
        print(f"  period {r.period:.10f}  min clearance {r.min_clearance:.6g}  "
              f"min normal force {r.min_normal_force:.6g}  RHS evaluations {r.nfev}")
    return 0 if r.success else 1


def cmd_reproduce(args) -> int:
    from .reproduce import reproduction_table
    rows, text = reproduction_table(args.preset)
    if args.json:
        print(json.dumps(rows))
    else:
        print(text)
    return 0 if all(r.get("ok", True) for r in rows) else 1


def cmd_bench(args) -> int:
    from .bench import run_bench
    if args.repeats < 3:
        raise UsageError(f"--repeats must be >= 3, got {args.repeats}")
    d = run_bench(repeats=args.repeats, progress=not args.json, lambdify=args.lambdify)
    if args.json:
        print(json.dumps(d))
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="passivewalk",
                 description="Stability of passive-dynamic walkers: the 3D walker of "
                             "Coleman, Garcia, Mombaur & Ruina (2001).")
    from . import __version__
    ap.add_argument("--version", action="version", version=f"passivewalk {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("reproduce", help="the paper's q*, period, max|lambda| beside ours")
    p.add_argument("--preset", default="coleman2001")
    p.add_argument("--json", action="store_true", help="print the table as JSON rows")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("fixed-point", help="find a periodic gait and its eigenvalues")
    _add_model_args(p)
    p.add_argument("--jacobian", choices=("exact", "fd"), default="exact",
                   help="exact (variational equations, default) or fd (central differences)")
    p.add_argument("--fd-step", type=float, default=1e-5, help="central-difference step")
    p.add_argument("--progress", action="store_true", help="report continuation progress")
    p.set_defaults(func=cmd_fixed_point)

    p = sub.add_parser("step", help="simulate one step from a post-heelstrike state")
    _add_model_args(p)
    p.add_argument("--state", help="q1,...,q8 (default: the preset's printed q*)")
    p.set_defaults(func=cmd_step)

    p = sub.add_parser("bench", help="time the compiled step map against the scipy baseline")
    p.add_argument("--repeats", type=int, default=30, help="baseline calls (compiled: 10x)")
    p.add_argument("--lambdify", action="store_true",
                   help="also time scipy + sympy.lambdify (no cse), the textbook baseline (slow)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_bench)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = build_parser()
    try:
        args = ap.parse_args(argv)
        return args.func(args)
    except (UsageError, ParameterError) as exc:
        print(f"passivewalk: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
