"""Where the paper's gait loses stability along W, R1 and Zcm: the first
Neimark-Sacker point on each side of the paper's value, at integration rtol = atol =
1e-12 and 1e-13, and their difference (the acceptance numbers of issue 10).

    PYTHONPATH=src python benchmarks/branch_acceptance.py
"""

from __future__ import annotations

import time

from passivewalk.analyses.branches import walker_branch
from passivewalk.model.parameters import get_preset
from passivewalk.solvers.branch import BranchSettings
from passivewalk.solvers.stepmap import Options

#: (parameter, target): the branch is followed from the paper's gait toward target.
CASES = [("W", 0.2), ("W", 1.2), ("R1", 0.3), ("Zcm", 0.6), ("Zcm", 0.05),
         ("alpha", 0.2), ("alpha", 0.01)]


def first_ns(param: str, target: float, rtol: float, ds_max: float = 0.05):
    opts = Options(rtol=rtol, atol=rtol, allow_scuff=True)
    p0 = getattr(get_preset("coleman2001").params, param)
    st = BranchSettings(max_points=200, target=target, directions=(1 if target > p0 else -1,),
                        follow_period_doubling=False, ds_max=ds_max, ds0=min(0.01, ds_max))
    t = time.perf_counter()
    res = walker_branch(param, options=opts, settings=st)
    secs = time.perf_counter() - t
    ns = [e for e in res.events if e["type"] == "neimark_sacker" and e["branch_id"] == 0]
    ns.sort(key=lambda e: abs(e["arclength"]))
    return (ns[0] if ns else None), secs, res


def stable_interval(res):
    """The run of stable points through the seed, and the events at its two ends."""
    pts = [p for p in res.points if p["branch_id"] == 0]
    i = next(k for k, p in enumerate(pts) if p["point_type"] == "seed")
    lo = hi = i
    while lo > 0 and pts[lo - 1]["stable"]:
        lo -= 1
    while hi < len(pts) - 1 and pts[hi + 1]["stable"]:
        hi += 1
    ends = []
    for k, step in ((lo, -1), (hi, 1)):
        nxt = pts[k + step] if 0 <= k + step < len(pts) else None
        ends.append((pts[k]["param_value"], pts[k]["point_type"],
                     nxt["point_type"] if nxt else "branch end"))
    return ends


def main() -> None:
    print(f"{'param':5s} {'side':5s} {'value (rtol 1e-12)':>20s} {'value (rtol 1e-13)':>20s} "
          f"{'difference':>10s} {'angle (rad)':>13s} {'|lambda| check':>14s}")
    for param, target in CASES:
        e12, s12, res = first_ns(param, target, 1e-12)
        e13, s13, _ = first_ns(param, target, 1e-13)
        e02, _, _ = first_ns(param, target, 1e-12, ds_max=0.02)
        side = "above" if target > getattr(get_preset("coleman2001").params, param) else "below"
        if e12 is None or e13 is None:
            print(f"{param:5s} {side:5s} no Neimark-Sacker point before {param}={target}")
            continue
        print(f"{param:5s} {side:5s} {e12['value']:20.12f} {e13['value']:20.12f} "
              f"{e12['value'] - e13['value']:10.2e} {e12['angle']:13.9f} "
              f"{abs(complex(*e12['eigenvalue'])):14.12f}   ({s12:.1f} s, {s13:.1f} s)")
        (v, t, n) = stable_interval(res)[1 if side == "above" else 0]
        print(f"      other path (ds_max 0.02 instead of 0.05): {e02['value']:.12f} "
              f"(difference {e02['value'] - e12['value']:.1e}); last stable point on this "
              f"side: {param}={v:.12f} ({t}; next: {n})")


if __name__ == "__main__":
    main()
