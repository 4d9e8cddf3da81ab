"""Checks of config values that a JSON schema cannot make, with messages naming the key."""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

__all__ = ["StudyConfigError", "NAME_CHARS", "check_name", "check_keys", "number", "integer",
           "positive"]

#: Characters of study, basin and ray-set names.
NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")


class StudyConfigError(ValueError):
    """A study configuration that cannot run; the message names the offending key."""



def number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise StudyConfigError(f"{where}: must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise StudyConfigError(f"{where}: must be finite, got {value!r}")
    return v


def check_keys(where: str, d: Mapping[str, Any], allowed: Sequence[str]) -> None:
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise StudyConfigError(f"{where}: unknown key {unknown[0]!r} (allowed: "
                               f"{', '.join(allowed)})")



def integer(where: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise StudyConfigError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def positive(where: str, value: Any) -> float:
    v = number(where, value)
    if v <= 0:
        raise StudyConfigError(f"{where}: must be > 0, got {value!r}")
    return v



def check_name(where: str, name: Any, what: str) -> None:
    if not isinstance(name, str) or not name or not name[0].isalpha() \
            or not set(name) <= NAME_CHARS:
        raise StudyConfigError(f"{where}: {what} names must start with a letter and contain "
                               "only letters, digits, '_' and '-'")

