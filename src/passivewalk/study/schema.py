"""The config schema: the one source of the config's keys, types, ranges and defaults.

``config.schema.yaml`` (beside this module, package data) is a JSON schema.
The workflow validates its config against it (``snakemake.utils.validate``);
:func:`check_config` validates the same way and turns the first error into a
:class:`~passivewalk.study._validate.StudyConfigError` whose message names the
key (``studies.tiny.grid[0].count: must be >= 1, got 0``; a subschema's
``x-error`` mapping gives the message of a validator where the generic one
would be unclear).  The dataclasses of the plan read their defaults from the
schema (:func:`default`), so a default is written once.  What a schema cannot
say -- a preset exists, stop >= start, finite numbers, valid seed parameters,
the studies a probe names -- is checked in Python by the parsers.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path
from typing import Any, Mapping

import yaml

from passivewalk.infra.files import canonical_json
from passivewalk.infra.memo import DiskMemo
from passivewalk.study._validate import StudyConfigError

__all__ = ["SCHEMA_PATH", "schema", "default", "check_config", "check_definition", "save_memo"]

#: The schema file (package data).
SCHEMA_PATH = Path(__file__).resolve().parent / "config.schema.yaml"

_TYPES = {"integer": "an integer", "number": "a number", "string": "a string",
          "object": "a mapping", "array": "a list", "boolean": "true or false",
          "null": "empty"}


@functools.lru_cache(maxsize=1)
def schema() -> dict[str, Any]:
    """The schema as a dict."""
    # libyaml's safe loader when PyYAML has it: the same dict (a test checks) in a
    # tenth of the time (~3 ms against ~25 ms, in every process that reads a plan)
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)(SCHEMA_PATH.read_text(encoding="utf-8"))
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def default(definition: str, *keys: str) -> Any:
    """The ``default`` of ``$defs.<definition>.properties.<key>...`` (nested objects by
    several keys); a KeyError if the schema gives none."""
    node = schema()["$defs"][definition]
    for k in keys:
        node = node["properties"][k]
    return node["default"]


def _where(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "config"


def _type_words(t) -> str:
    return " or ".join(_TYPES.get(x, x) for x in ([t] if isinstance(t, str) else t))


def _message(e) -> str:
    where, v, s, kind = _where(e.absolute_path), e.instance, e.schema, e.validator
    custom = (s.get("x-error") or {}).get(kind) if isinstance(s, Mapping) else None
    if custom:
        return f"{where}: " + custom.format(value=v, known=", ".join(map(str, s.get("enum", []))))
    if kind == "additionalProperties":
        allowed = list(s.get("properties", {}))
        extra = sorted(set(v) - set(allowed))
        return f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(allowed)})"
    if kind == "required":
        missing = [k for k in e.validator_value if k not in v]
        return f"{where}: missing key {missing[0]!r}"
    if kind == "type":
        return f"{where}: must be {_type_words(e.validator_value)}, got {v!r}"
    if kind == "minimum":
        words = "an integer >= " if s.get("type") == "integer" else ">= "
        return f"{where}: must be {words}{e.validator_value}, got {v!r}"
    if kind == "exclusiveMinimum":
        return f"{where}: must be > {e.validator_value}, got {v!r}"
    if kind == "enum":
        return f"{where}: {v!r} is not one of {', '.join(map(str, e.validator_value))}"
    return f"{where}: {e.message}"


#: Values found valid, by the sha256 of the schema's file, the part of it checked and
#: the value's canonical JSON: a job re-validates its study's dict, which the
#: workflow's plan validated before it, and would otherwise import jsonschema for it
#: (~55 ms of every job's start).  Validating the same value against the same
#: schema cannot give another answer, so the memo is only ever a shortcut.
_VALID = DiskMemo("validated-v2.json", valid=lambda v: v is True)


@functools.lru_cache(maxsize=1)
def _schema_digest() -> bytes:
    return hashlib.sha256(SCHEMA_PATH.read_bytes()).digest()


def _memo_key(part: str, value: Any) -> str | None:
    try:
        text = canonical_json(value)
    except (TypeError, ValueError):      # not plain JSON (e.g. a numpy number): validate
        return None
    return hashlib.sha256(_schema_digest() + f"\0{part}\0{text}".encode()).hexdigest()


def save_memo() -> None:
    """Write the values found valid since the last save (also done at exit)."""
    _VALID.save()


def _check(sch: Mapping[str, Any], value: Any, prefix: str = "", *, part: str) -> None:
    key = _memo_key(part, value)
    if key is not None and _VALID.get(key):
        return
    from jsonschema import Draft202012Validator       # ~55 ms: only when validating
    errors = list(Draft202012Validator(sch).iter_errors(value))
    if not errors and key is not None:
        _VALID.put(key, True)
    if errors:
        e = min(errors, key=lambda e: (len(e.absolute_path), _where(e.absolute_path)))
        msg = _message(e)
        if prefix:
            msg = prefix + (msg[len("config"):] if msg.startswith("config:") else
                            ("." if not msg.startswith("[") else "") + msg)
        raise StudyConfigError(msg)


def check_config(config: Any) -> None:
    """Validate ``config`` against the schema (nothing is filled in); raise
    :class:`StudyConfigError` naming the first offending key."""
    _check(schema(), config, part="config")


def check_definition(definition: str, value: Any, where: str) -> None:
    """Validate ``value`` against ``$defs.<definition>`` (e.g. a study's dict as a job
    receives it); errors are named from ``where``."""
    _check({"$ref": f"#/$defs/{definition}", "$defs": schema()["$defs"]}, value, where,
           part=f"$defs/{definition}")
