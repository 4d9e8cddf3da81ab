"""Golden comparisons: a gait table against committed expected rows, per column.

Each float column has a tolerance that says what the number is known to: a
relative one for O(1) quantities (parameters, q*, period, eigenvalues, forces),
and for quantities that are zero up to rounding -- the fixed-point residual,
the step map's structural zero eigenvalue -- an absolute *threshold*: both
values must lie at or below it (their digits are rounding noise; comparing
them relatively would be meaningless, and comparing them against
``1e-9 * max(1, |a|, |b|)`` checks nothing).  The table is documented next to
the column table in ``docs/workflow.md``.

Two values a, b (both finite) agree when

    |a - b| <= abs + rel * max(|a|, |b|),   or   max(|a|, |b|) <= zero

and two missing values (NaN/null) agree; a missing and a present one do not.
Non-float columns must be equal (a null string equals an empty one: CSV
cannot tell them apart).  ``seconds`` (wall clock) is excluded.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from passivewalk.model.names import PARAM_NAMES, STATE_NAMES
from passivewalk.study.dataset import DETERMINISTIC_EXCLUDE, _frame, _norm, read_csv, read_table


@dataclass(frozen=True)
class Tolerance:
    """Agreement of two floats: |a - b| <= abs + rel max(|a|, |b|), or both <= zero.

    rel : relative tolerance (dimensionless).  abs : absolute floor, in the
    column's unit.  zero : values at or below this modulus count as zero (the
    column's structural zeros); 0 disables it.  why : where the number comes from.
    """

    rel: float = 0.0
    abs: float = 0.0
    zero: float = 0.0
    why: str = ""

    def agree(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Element-wise agreement of two float arrays (NaN agrees with NaN only)."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        na, nb = np.isnan(a), np.isnan(b)
        with np.errstate(invalid="ignore"):
            big = np.maximum(np.abs(a), np.abs(b))
            close = np.abs(a - b) <= self.abs + self.rel * big
            if self.zero > 0:
                close |= big <= self.zero
            close |= (a == b)                     # equal infinities
        return np.where(na | nb, na & nb, close)


#: Per-column tolerances of the gait tables (first matching pattern wins).
TOLERANCES: dict[str, Tolerance] = {
    # inputs: the config's numbers and their linspace grid, stored exactly
    **{n: Tolerance(rel=1e-15, why="input") for n in PARAM_NAMES},
    # the fixed point, solved to max|P(q) - q| <= 1e-12 with integration tolerances
    # 1e-12: reproducible to ~1e-11 (|(J - I)^-1| ~ 10)
    **{n: Tolerance(rel=1e-9, abs=1e-10, why="Newton tol 1e-12 x |(J-I)^-1|")
       for n in STATE_NAMES},
    "period": Tolerance(rel=1e-9, why="event located to |h_sw| <= 1e-14 at the fixed point"),
    # eigenvalues of the exact Jacobian (variational equations at rtol 1e-12);
    # one eigenvalue is zero to rounding (~1e-15): below 1e-9 it is the zero
    "max_abs_eigenvalue": Tolerance(rel=1e-9, why="Jacobian to ~1e-10"),
    "eig_abs_*": Tolerance(rel=1e-9, zero=1e-9, why="Jacobian to ~1e-10; structural zero"),
    "eig_re_*": Tolerance(rel=1e-9, abs=1e-10, zero=1e-9, why="Jacobian to ~1e-10"),
    "eig_im_*": Tolerance(rel=1e-9, abs=1e-10, zero=1e-9, why="Jacobian to ~1e-10; 0 if real"),
    # located on the dense output (clearance) / sampled at integrator steps (force)
    "min_clearance": Tolerance(rel=1e-8, abs=1e-12, why="root of dh_sw/dt on dense output"),
    "min_normal_force": Tolerance(rel=1e-8, why="located on the dense output (1e-10 in t)"),
    "friction_required": Tolerance(rel=1e-8, why="located on the dense output (1e-10 in t)"),
    "impulse_friction_required": Tolerance(rel=1e-8, why="impact map of q*"),
    "normal_impulse": Tolerance(rel=1e-8, why="impact map of q*"),
    # zero to rounding: only "at or below the Newton tolerance" is meaningful
    "residual": Tolerance(zero=1e-12, why="Newton stops at max|P(q) - q| <= 1e-12"),
    # robustness measures of J (to ~1e-10): kappa amplifies J's error by about kappa;
    # the GSN's C and D_s are central differences (step 1e-5: rounding ~1e-7)
    "growth": Tolerance(rel=1e-6, why="||J^n|| up to n = 200, J to ~1e-10: ~n 1e-10 if unstable"),
    "kappa": Tolerance(rel=1e-6, why="1/|y^H x|: J's error times ~kappa"),
    "rho_1e_*": Tolerance(rel=1e-8, why="criss-cross to 1e-12 of J to ~1e-10"),
    "gsn*": Tolerance(rel=1e-5, why="central differences, step 1e-5 (rounding ~1e-7)"),
    # anything else (basin, ray and decay tables): O(1) numbers from the same solvers
    "*": Tolerance(rel=1e-9, abs=1e-12, why="default"),
}


def tolerance_for(column: str, table: Mapping[str, Tolerance] = TOLERANCES) -> Tolerance:
    """The tolerance of ``column``: the first pattern of ``table`` (fnmatch) it matches."""
    for pattern, tol in table.items():
        if fnmatch.fnmatchcase(column, pattern):
            return tol
    raise KeyError(f"no tolerance for column {column!r}")


def compare_golden(actual, expected, *, keys: Sequence[str] = ("study", "col", "row"),
                   exclude: Iterable[str] = DETERMINISTIC_EXCLUDE,
                   tolerances: Mapping[str, Tolerance] = TOLERANCES) -> list[str]:
    """Differences between two gait tables (pyarrow Tables or DataFrames) with
    per-column tolerances; [] when they agree.  Rows are matched after sorting by
    ``keys``; each message names the column, its tolerance and the first row."""
    import pandas as pd
    a, e = _frame(actual), _frame(expected)
    exclude = set(exclude)
    ca = [c for c in a.columns if c not in exclude]
    ce = [c for c in e.columns if c not in exclude]
    if set(ca) != set(ce):
        return [f"columns differ: only in actual {sorted(set(ca) - set(ce))}, "
                f"only in expected {sorted(set(ce) - set(ca))}"]
    if len(a) != len(e):
        return [f"row counts differ: {len(a)} vs {len(e)}"]
    ks = [k for k in keys if k in ca]
    if ks:
        a = a.sort_values(ks, kind="mergesort").reset_index(drop=True)
        e = e.sort_values(ks, kind="mergesort").reset_index(drop=True)
    problems: list[str] = []
    for c in ce:
        x, y = a[c], e[c]
        if pd.api.types.is_float_dtype(x) or pd.api.types.is_float_dtype(y):
            xv = pd.to_numeric(x, errors="coerce").to_numpy(dtype=float, na_value=np.nan)
            yv = pd.to_numeric(y, errors="coerce").to_numpy(dtype=float, na_value=np.nan)
            tol = tolerance_for(c, tolerances)
            bad = ~tol.agree(xv, yv)
            how = f" (rel {tol.rel:g}, abs {tol.abs:g}, zero {tol.zero:g})"
        else:
            xs = x.astype(object).where(x.notna(), None).tolist()
            ys = y.astype(object).where(y.notna(), None).tolist()
            bad = np.array([_norm(p) != _norm(q) for p, q in zip(xs, ys)], dtype=bool)
            how = ""
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            where = ", ".join(f"{kk}={a.loc[k, kk]}" for kk in ks)
            problems.append(f"column {c!r}{how}: {int(bad.sum())} row(s) differ, first at "
                            f"[{where}]: {a.loc[k, c]!r} vs {e.loc[k, c]!r}")
    return problems


def compare_with_expected(actual_path: str, expected_csv: str, **kw) -> list[str]:
    """Differences between an aggregate Parquet file and a CSV of expected rows."""
    return compare_golden(read_table(actual_path), read_csv(expected_csv), **kw)
