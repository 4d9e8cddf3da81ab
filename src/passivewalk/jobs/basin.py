"""Jobs of the basins of attraction: slices, ray batches, ray sets and their summary.

Each reads the study's seed file (checked against the study's config hash),
calls :mod:`passivewalk.study.probes` and writes Parquet atomically; the
probe's spec and its hash are in the metadata beside the study's provenance.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import pandas as pd
import pyarrow as pa

from passivewalk import __version__
from passivewalk.infra.files import canonical_json
from passivewalk.jobs._common import (as_study, checked_table, job, job_fingerprint, log,
                                      read_records, seed_gait, study_metadata, write_frame)
from passivewalk.study.dataset import (FORMAT_VERSION, METADATA_KEY, git_info, read_metadata,
                                       write_table_atomic)
from passivewalk.study.probes import rays_summary, solve_basin, solve_rays
from passivewalk.study.specs import BasinSpec, RaySpec
from passivewalk.study.summary import SUMMARY_SCHEMA, basin_summary_rows

__all__ = ["CODE", "run_basin_slice", "run_ray_batch", "run_ray_aggregate", "run_basin_summary"]

#: Fingerprint of this module's code (``code_hash`` of the files it writes).
CODE = job_fingerprint(__name__)


@job
def run_basin_slice(spec: Mapping[str, Any], study_spec: Mapping[str, Any], seed: str,
                    output: str, *, threads: int = 1) -> None:
    """Basin job: read the study's seed, compute the slice, write Parquet."""
    basin = BasinSpec.from_dict(spec)
    study = as_study(study_spec)
    [seed_rec] = read_records(seed, study, "seed")
    frame, settings = solve_basin(basin, study, seed_rec, threads)
    md = study_metadata(study, "basin_slice", CODE)
    md.update(basin=basin.to_dict(), basin_hash=basin.config_hash, settings=settings)
    write_frame(frame, md, output)


@job
def run_ray_batch(spec: Mapping[str, Any], study_spec: Mapping[str, Any], batch: int,
                  seed: str, output: str, *, threads: int = 1) -> None:
    """Ray job: one batch of a ray set of a study's seed gait, written as Parquet
    (the hive key ``batch`` is in the path, not in the file)."""
    rays = RaySpec.from_dict(spec)
    study, rec, _ = seed_gait(study_spec, seed)
    frame, settings = solve_rays(rays, int(batch), study, rec, threads)
    summary = rays_summary(frame, rays.n_samples)
    log.info("rays %s batch %d: %s", rays.name, batch, summary)
    md = study_metadata(study, "ray_batch", CODE)
    md.update(rays=rays.to_dict(), rays_hash=rays.config_hash, batch=int(batch),
              settings=settings, summary=summary)
    write_frame(frame, md, output)


@job
def run_ray_aggregate(spec: Mapping[str, Any], study_spec: Mapping[str, Any],
                      parts: Sequence[str], output: str, *, threads: int = 1) -> None:
    """Aggregate job: every batch of a ray set into one file sorted by ``ray``
    (with a ``batch`` column), checked complete; the summary in its metadata."""
    rays = RaySpec.from_dict(spec)
    study = as_study(study_spec)
    frames, batches, settings = [], [], {}
    for p in parts:
        table = checked_table(p, "ray_batch", rays_hash=rays.config_hash)
        md = read_metadata(table)
        f = table.to_pandas()
        f.insert(1, "batch", int(md["batch"]))
        frames.append(f)
        batches.append(int(md["batch"]))
        settings = {k: v for k, v in md["settings"].items() if k != "ray_offset"}
    if sorted(batches) != list(range(rays.n_batches)):
        raise ValueError(f"rays {rays.name}: batches {sorted(batches)}, expected "
                         f"0..{rays.n_batches - 1}")
    frame = pd.concat(frames, ignore_index=True).sort_values("ray", kind="mergesort")
    frame = frame.reset_index(drop=True)
    if frame["ray"].tolist() != list(range(rays.k)):
        raise ValueError(f"rays {rays.name}: rays incomplete or duplicated")
    summary = rays_summary(frame, rays.n_samples)
    log.info("rays %s: %s", rays.name, summary)
    md = study_metadata(study, "rays", CODE)
    md.update(rays=rays.to_dict(), rays_hash=rays.config_hash, settings=settings,
              summary=summary)
    write_frame(frame, md, output)


@job
def run_basin_summary(slices: Sequence[str], rays: Sequence[str], output: str, *,
                      threads: int = 1) -> None:
    """Summary job: :func:`basin_summary_rows` of every slice and ray set, as Parquet."""
    rows = basin_summary_rows(slices, rays)
    for r in rows:
        log.info("%s %s: converged fraction %s, median radius %s", r["kind"], r["name"],
                 r.get("converged_fraction"), r.get("radius_median"))
    md = {"format": "passivewalk-basins", "format_version": FORMAT_VERSION,
          "kind": "basin_summary", "sources": [r["source"] for r in rows],
          "package_version": __version__, "code_hash": CODE, **git_info()}
    schema = SUMMARY_SCHEMA.with_metadata({METADATA_KEY: canonical_json(md).encode()})
    write_table_atomic(pa.Table.from_pylist(rows, schema=schema), output)
    log.info("wrote %d rows to %s", len(rows), output)


