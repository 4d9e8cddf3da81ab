"""The model's exception and warning classes (no numpy here: a job that only needs
to filter the warning does not import the model)."""

from __future__ import annotations

__all__ = ["ParameterError", "ParameterWarning"]


class ParameterError(ValueError):
    """Invalid walker parameters; the message names the field."""


class ParameterWarning(UserWarning):
    """Parameters accepted, but worth a look (e.g. a rounded inertia tensor)."""
