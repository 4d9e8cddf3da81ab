"""The config error, and the one check of values that a JSON schema cannot make."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["StudyConfigError", "finite"]


class StudyConfigError(ValueError):
    """A study configuration that cannot run; the message names the offending key."""


def finite(where: str, value: Any) -> float:
    """``value`` as a float; an error naming ``where`` unless it is a finite number
    (the schema says "number", which lets NaN and infinities through)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise StudyConfigError(f"{where}: must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise StudyConfigError(f"{where}: must be finite, got {value!r}")
    return v
