"""The decay job: perturbations of a study's seed gait, step by step, as Parquet."""

from __future__ import annotations

from typing import Any, Mapping

from passivewalk.analyses.decay import late_decay_rate
from passivewalk.jobs._common import job, job_fingerprint, seed_gait, study_metadata, write_frame
from passivewalk.study.probes import decay_of, finite_or_none
from passivewalk.study.specs import GaitFigures

__all__ = ["CODE", "run_decay"]

#: Fingerprint of this module's code (``code_hash`` of the files it writes).
CODE = job_fingerprint(__name__)


@job
def run_decay(spec: Mapping[str, Any], gait: Mapping[str, Any], seed: str, output: str, *,
              threads: int = 1) -> None:
    """Decay job: :func:`passivewalk.study.probes.decay_of` the study's seed gait, as
    Parquet; the seed's max|lambda| and each curve's
    :func:`passivewalk.analyses.decay.late_decay_rate` in the metadata."""
    study, rec, _ = seed_gait(spec, seed)
    g = GaitFigures.from_dict(gait)
    frame = decay_of(g, study, rec)
    rates = {lab: late_decay_rate(df) for lab, df in frame.groupby("label", sort=False)}
    md = study_metadata(study, "decay", CODE)
    md.update(gait=g.to_dict(), max_abs_eigenvalue=rec.get("max_abs_eigenvalue"),
              late_rates=finite_or_none(rates))
    write_frame(frame, md, output)
