"""Reading study configs safely.

Config files are plain YAML read with ``yaml.safe_load`` (no Python objects,
no templating).  Snakemake's own ``configfile:``/``--configfile`` loader runs
YAML through YTE, which evaluates embedded Python when a file opts in with
``__use_yte__: true``; the workflow therefore reads its config itself, from
``config/config.yaml`` or the path given as ``--config configfile=PATH``.
"""

from __future__ import annotations

import copy
import os
from typing import Any, Mapping

import yaml

DEFAULT_CONFIG = os.path.join("config", "config.yaml")


class ConfigFileError(ValueError):
    """A config file that cannot be read as plain YAML; the message names it."""


def load_config_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """The mapping in YAML file ``path`` (safe loading); errors name the file."""
    try:
        with open(path, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except FileNotFoundError:
        raise ConfigFileError(f"config file {path}: not found") from None
    except yaml.YAMLError as exc:
        raise ConfigFileError(f"config file {path}: not valid YAML ({exc})") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigFileError(f"config file {path}: the top level must be a mapping")
    if "__use_yte__" in data:
        raise ConfigFileError(f"config file {path}: YTE templating (__use_yte__) is not "
                              "allowed: configs are plain YAML")
    return data


def merge_config(config: dict) -> str:
    """Fill Snakemake's ``config`` (in place) from the safe config file.

    Keys already in ``config`` (from ``--config key=value`` on the command line)
    take precedence over the file's, as with Snakemake's ``configfile:``.  The
    file is ``config['configfile']`` when given, else ``config/config.yaml``;
    returns its path.
    """
    path = config.pop("configfile", DEFAULT_CONFIG)
    cli = copy.deepcopy(config)
    data = load_config_yaml(path)
    config.clear()
    config.update(data)
    _deep_update(config, cli)
    return str(path)


def _deep_update(base: dict, new: dict) -> None:
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            _deep_update(base[k], v)
        else:
            base[k] = v


def config_source(config: Mapping[str, Any], path: str | None = None) -> str | None:
    """The config file's path (default ``config/config.yaml``) if the resolved
    workflow config is that file's content (no ``--config`` overrides), else None
    (the report then says so; the resolved config is in the report either way)."""
    path = path or DEFAULT_CONFIG
    try:
        return path if load_config_yaml(path) == dict(config) else None
    except ConfigFileError:
        return None
