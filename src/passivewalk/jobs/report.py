"""The report job: ``results/report.html`` (:func:`passivewalk.presentation.report.build_report`)."""

from __future__ import annotations

from typing import Any, Mapping

from passivewalk.jobs._common import job, job_fingerprint, log
from passivewalk.presentation.report import build_report

__all__ = ["CODE", "run_report"]

#: Fingerprint of this module's code (shown in the report's provenance).
CODE = job_fingerprint(__name__)


@job
def run_report(manifest: Mapping[str, Any], output: str, *, threads: int = 1) -> None:
    """Report job: :func:`build_report` of ``manifest`` to ``output``."""
    out = build_report(manifest, output, code_hash=CODE)
    log.info("wrote %s (%d bytes, %d items)", out, out.stat().st_size, len(manifest["items"]))
