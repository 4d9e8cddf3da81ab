"""A memo on disk: values by key in one JSON file in the cache's base directory.

For results that are pure functions of their key (the key holds everything the
value depends on), worth keeping across processes because every workflow job or
Snakemake start would compute them again: the fingerprints' parsed imports, the
config values the schema accepted.  The file is read once per process and, when
something was added, written atomically at exit (or by :meth:`DiskMemo.save`); a
missing, damaged or unwritable file only means computing again.
"""

from __future__ import annotations

import atexit
import json
from pathlib import Path
from typing import Any, Callable

from passivewalk.infra.cache import base_dir
from passivewalk.infra.files import write_text_atomic

__all__ = ["DiskMemo"]


class DiskMemo:
    """Values by key in ``base_dir() / name`` (``name`` may be a function, called when
    the file is first needed).  ``valid(value)`` screens what the file holds (anything
    else counts as absent); at most ``max_entries`` are written, the newest."""

    def __init__(self, name: str | Callable[[], str], *, max_entries: int = 2000,
                 valid: Callable[[Any], bool] = lambda value: True):
        self._name = name
        self._max = max_entries
        self._valid = valid
        self._entries: dict[str, Any] | None = None
        self._registered = False
        #: True while something was added and not yet written.
        self.dirty = False

    @property
    def path(self) -> Path:
        return base_dir() / (self._name() if callable(self._name) else self._name)

    def _load(self) -> dict[str, Any]:
        if self._entries is None:
            try:
                data = json.loads(self.path.read_text(encoding="utf-8"))
                self._entries = data if isinstance(data, dict) else {}
            except (OSError, ValueError):
                self._entries = {}
        return self._entries

    def get(self, key: str) -> Any | None:
        """The value remembered for ``key``, or None."""
        value = self._load().get(key)
        return value if value is not None and self._valid(value) else None

    def put(self, key: str, value: Any) -> None:
        """Remember ``value`` (JSON) for ``key``; written at exit at the latest."""
        self._load()[key] = value
        self.dirty = True
        if not self._registered:
            atexit.register(self.save)
            self._registered = True

    def save(self) -> None:
        """Write what was added since the last save (atomically; a failure to write
        is harmless)."""
        if not self.dirty or self._entries is None:
            return
        items = list(self._entries.items())[-self._max:]
        try:
            write_text_atomic(self.path, json.dumps(dict(items), separators=(",", ":")))
        except OSError:
            return
        self.dirty = False

    def forget(self) -> None:
        """Drop what this process holds (the next use reads the file again), as a new
        process would start."""
        self._entries = None
        self.dirty = False
