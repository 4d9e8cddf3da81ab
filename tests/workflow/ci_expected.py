"""The CI study's results against .test/expected, one comparison for every route that
runs it (local Snakemake, job order, SLURM): per-column tolerances of
:mod:`passivewalk.study.golden`."""

from __future__ import annotations

from pathlib import Path

from passivewalk.study import golden as G
from passivewalk.study import paths as P
from passivewalk.study.dataset import DETERMINISTIC_EXCLUDE, read_csv, read_table

EXPECTED = Path(__file__).resolve().parents[2] / ".test" / "expected"
#: Branch and boundary tables: their test-function columns vanish at located events
#: (rounding noise there), so floats agree to 1e-9 absolute or relative.
LOOSE = {"*": G.Tolerance(rel=1e-9, abs=1e-9, why="test functions are 0 at events")}
#: Wall-clock columns of the optimisation records (not reproducible).
OPT_TIMING = (*DETERMINISTIC_EXCLUDE, "elapsed_s")


def expected_pairs(plan, studies=None):
    """(result path relative to the run directory, expected CSV, row keys[, tolerances]) of a
    plan."""
    out = [(P.STUDY.format(study=s), EXPECTED / f"{s}.csv", ("study", "col", "row"))
           for s in (plan.studies if studies is None else studies)]
    if studies is not None:
        return out
    out += [(P.BASIN.format(basin=b), EXPECTED / f"basin_{b}.csv", ("i_a", "i_b"))
            for b in plan.basins]
    out += [(P.RAYS.format(rays=r), EXPECTED / f"rays_{r}.csv", ("ray",)) for r in plan.rays]
    if plan.basins or plan.rays:
        out.append((P.BASIN_SUMMARY, EXPECTED / "basin_summary.csv", ("kind", "name")))
    out += [(P.DECAY.format(study=g), EXPECTED / f"decay_{g}.csv", ("label", "step"))
            for g in plan.gaits]
    out += [(P.OPT_HISTORY.format(opt=o), EXPECTED / f"opt_{o}.csv", ("start_id", "evaluation"))
            for o in plan.optimize]
    out += [(path.format(branch=b), EXPECTED / f"branch_{b}_{part}.csv",
             ("branch_id", "arclength", "type"), LOOSE)
            for b in plan.branches
            for part, path in (("points", P.BRANCH_POINTS), ("events", P.BRANCH_EVENTS))]
    out += [(P.BOUNDARY.format(study=c.study, boundary=n), EXPECTED / f"boundary_{n}.csv",
             ("half", "status", "q"), LOOSE) for n, c in plan.boundaries.items()]
    return out


def mismatches(run_dir: Path, plan, studies=None) -> list[str]:
    """Every difference between a run's results and the expected rows ([] if none)."""
    problems = []
    for rel, csv, keys, *tol in expected_pairs(plan, studies):
        problems += [f"{rel}: {m}" for m in
                     G.compare_golden(read_table(Path(run_dir) / rel), read_csv(csv), keys=keys,
                                      exclude=OPT_TIMING, tolerances=tol[0] if tol else G.TOLERANCES)]
    return problems


def exact_mismatches(a, b, keys) -> list[str]:
    """Differences between two tables of the same computation, to the last bit
    (wall-clock columns excluded)."""
    return G.compare_golden(a, b, keys=keys, exclude=OPT_TIMING, tolerances={"*": G.Tolerance()})
