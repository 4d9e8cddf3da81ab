"""``passivewalk warm``: fill numba's compile cache, the kernel groups in parallel processes.

Kept apart from cli/main.py (which only registers it).  What it runs:
:func:`passivewalk.solvers.warmup.warm`; where the cache is:
:mod:`passivewalk.infra.cache` (``PASSIVEWALK_CACHE_DIR``).
"""

from __future__ import annotations

import argparse
import json

__all__ = ["register", "cmd_warm"]


def _processes(text: str) -> int:
    """``--processes``: a whole number >= 1 (argparse reports anything else in one line)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


def register(sub) -> None:
    """Add the ``warm`` subcommand to the subparsers ``sub``."""
    p = sub.add_parser("warm", help="compile every kernel into the on-disk cache (parallel "
                                    "processes), so later commands start warm")
    p.add_argument("--processes", type=_processes, default=2,
                   help="compile processes at once (default 2; at most one per kernel group)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.set_defaults(func=cmd_warm)


def cmd_warm(args) -> int:
    """Warm the cache; exit status 0 if every kernel then loads from it, else 1 (a bad
    argument is exit status 2, from the parser)."""
    from passivewalk.solvers.warmup import warm
    r = warm(processes=args.processes)
    if args.json:
        print(json.dumps(r))
    else:
        what = (f"compiled in {r['processes']} process(es)" if r["compiled"]
                else "already warm: nothing compiled")
        print(f"status: {r['status']}{' (' + r['reason'] + ')' if r['reason'] else ''}")
        print(f"  cache      {r['numba_cache_dir']}")
        print(f"  {what}, {r['seconds']:.1f} s; {r['cache_hits']} kernels load from the cache")
        for child in r["groups"]:
            for g in child.get("reports", []):
                print(f"  group {g['group']:10s} {g['seconds']:6.1f} s wall "
                      f"{g['cpu_seconds']:6.1f} s CPU  {g['compiled']} signatures compiled")
            if "reports" not in child:
                print(f"  group(s) {', '.join(child['groups'])} failed "
                      f"(exit {child['returncode']}): {child.get('stderr', '')[-300:]}")
    return 0 if r["status"] == "ok" else 1
