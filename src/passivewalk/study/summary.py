"""The basins in numbers: one row per basin slice and per ray set, read from their files.

The table of ``results/basins/summary.parquet`` (:data:`SUMMARY_SCHEMA`), also
read by the report when there is no summary file.
"""

from __future__ import annotations

from typing import Any, Sequence

import pyarrow as pa

from passivewalk.infra.files import canonical_json
from passivewalk.analyses.basin import slice_summary
from passivewalk.study.dataset import read_metadata, read_table
from passivewalk.study.probes import finite_or_none
from passivewalk.study.specs import RaySpec

__all__ = ["SUMMARY_SCHEMA", "basin_summary_rows"]


def _summary_schema() -> pa.Schema:
    s, i, f = pa.string(), pa.int64(), pa.float64()
    return pa.schema([
        ("kind", s), ("name", s), ("study", s), ("source", s), ("config_hash", s),
        ("description", s), ("n", i), ("n_converged", i), ("n_walking", i), ("n_fell", i),
        ("n_invalid", i), ("converged_fraction", f), ("converged_fraction_valid", f),
        ("steps_median", f), ("steps_max", i), ("fell_by_status", s),
        ("radius_min", f), ("radius_q10", f), ("radius_q25", f), ("radius_median", f),
        ("radius_mean", f), ("radius_q75", f), ("radius_q90", f), ("radius_max", f),
        ("radius_maxnorm_min", f), ("n_censored", i), ("n_not_star_shaped", i),
        ("n_no_gait", i), ("bounded_by", s), ("conv_tol", f), ("n_steps", i)])


#: Columns of ``results/basins/summary.parquet``.
SUMMARY_SCHEMA = _summary_schema()


#: Radius statistics of a ray set's summary that the summary table keeps.
RAY_STATS = ("converged_fraction", "radius_min", "radius_q10", "radius_q25", "radius_median",
             "radius_mean", "radius_q75", "radius_q90", "radius_max", "radius_maxnorm_min",
             "n_censored", "n_not_star_shaped", "n_no_gait")


def _row(kind: str, name: str, path, md, config_hash: str, description: str,
         **columns: Any) -> dict[str, Any]:
    return {"kind": kind, "name": name, "study": md["study"], "source": str(path),
            "config_hash": config_hash, "description": description, **columns,
            "conv_tol": md["settings"].get("conv_tol"), "n_steps": md["settings"].get("n_steps")}


def basin_summary_rows(slices: Sequence[str], rays: Sequence[str]) -> list[dict[str, Any]]:
    """One row per basin slice (``kind`` slice: outcome counts, converged fraction,
    steps to converge) and per ray set (``kind`` rays: radius statistics, censored
    and non-star-shaped counts, the converged fraction of the regular samples)."""
    rows = []
    for path in slices:
        table = read_table(path)
        md = read_metadata(table)
        s = finite_or_none(slice_summary(table.to_pandas()))
        b = md["basin"]
        a_, b_ = b["a"], b["b"]
        rows.append(_row("slice", b["name"], path, md, md["basin_hash"],
                         f"{a_['coord']} × {b_['coord']}: {a_['count']} × {b_['count']} "
                         f"cells, Δ{a_['coord']} in [{a_['start']:g}, {a_['stop']:g}], "
                         f"Δ{b_['coord']} in [{b_['start']:g}, {b_['stop']:g}]",
                         n=s["n_cells"], fell_by_status=canonical_json(s["fell_by_status"]),
                         **{k: s[k] for k in ("n_converged", "n_walking", "n_fell", "n_invalid",
                                              "converged_fraction", "converged_fraction_valid",
                                              "steps_median", "steps_max")}))
    for path in rays:
        md = read_metadata(read_table(path))
        s, r = md["summary"], md["rays"]
        rows.append(_row("rays", r["name"], path, md, md["rays_hash"],
                         f"{r['k']} random rays (seed {r['seed']}, "
                         f"{RaySpec.from_dict(r).n_batches} batches), "
                         f"{r['n_samples']} samples up to r_max={r['r_max']:g}, "
                         f"{r['n_bisect']} bisections",
                         n=s["n_rays"], bounded_by=canonical_json(s.get("bounded_by", {})),
                         **{k: s.get(k) for k in RAY_STATS}))
    return rows
