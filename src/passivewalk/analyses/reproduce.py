"""The paper's numbers beside ours: q*, step period, largest eigenvalue modulus.

:func:`comparison_rows` is the one builder of these rows: the CLI's
``passivewalk reproduce`` and the workflow's ``results/reproduction/*.csv`` both use it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from passivewalk.model.names import STATE_NAMES
from passivewalk.model.parameters import get_preset

__all__ = ["BOUNDS", "QUANTITIES", "comparison_rows"]

#: Acceptance bounds: the paper prints q* to 5 decimals, tau* to 5, max|lambda| to 7
#: (its own error estimate is 1e-7).
BOUNDS = {"state": 5e-5, "period": 2e-5, "max_abs_eigenvalue": 1e-6}
#: The compared quantities, in order.
QUANTITIES = (*STATE_NAMES, "period", "max_abs_eigenvalue")


def comparison_rows(preset: str, ours: Mapping[str, Any], ok: bool = True
                    ) -> list[dict[str, Any]]:
    """Rows (preset, quantity, paper, ours, difference, bound, ok) of ``ours``
    (values by :data:`QUANTITIES`; None or NaN where there is no gait) beside the
    preset's published values; ``ok`` False (no gait) makes every row not ok."""
    pre = get_preset(preset)
    paper = dict(zip(STATE_NAMES, pre.state), period=pre.period,
                 max_abs_eigenvalue=pre.max_abs_eigenvalue)
    rows = []
    for q in QUANTITIES:
        v = ours.get(q)
        o = float(v) if v is not None else math.nan
        diff = o - float(paper[q])
        bound = BOUNDS.get(q, BOUNDS["state"])
        rows.append({"preset": pre.name, "quantity": q, "paper": float(paper[q]), "ours": o,
                     "difference": diff, "bound": bound, "ok": bool(ok and abs(diff) <= bound)})
    return rows
