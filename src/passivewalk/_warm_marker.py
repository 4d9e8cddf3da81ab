"""The marker of a filled compile cache: "every kernel is on disk, for these sources here".

The workflow's first job (``warm_cache``) compiles, or loads, every kernel before
any other job starts, so that no two processes compile into one numba cache at
once (numba 0.68 can then leave an index pointing at another signature's code).
Once it has, :func:`write` leaves a marker in the cache directory, and a later
``warm_cache`` job that finds a valid marker (:func:`read`) need not import numba
at all: ~0.3 s instead of ~1.5 s on the critical path of every study.

A marker is valid for one package directory on one kind of CPU only, and only
while numba would still use what it compiled then.  numba's cache is keyed on
more than the sources :mod:`passivewalk._cache` hashes: its subdirectories are
named by the absolute source directory, each index is stamped with its source
file's modification time and size (a ``git checkout`` that rewrites a file
unchanged still makes numba recompile), and each entry with the CPU.  So the
marker's file name holds a hash of the package directory and of the CPU, and
the marker records the stamp of every kernel source and the index files that
were there; :func:`read` returns None if any of these has changed or gone.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
from pathlib import Path
from typing import Any, Mapping

from passivewalk import _cache
from passivewalk._files import write_text_atomic

__all__ = ["host_key", "marker_path", "write", "read"]

#: Bumped when the marker's content changes meaning.
_FORMAT = 1


def _cpu() -> str:
    """What identifies this CPU to numba's cache (model and feature flags)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            text = f.read(65536)
    except OSError:
        text = ""
    fields = {}
    for line in text.splitlines():
        if not line.strip():
            break                   # the first processor's block is enough
        key, _, value = line.partition(":")
        fields[key.strip()] = value.strip()
    parts = [platform.machine(), fields.get("model name", platform.processor()),
             fields.get("flags", fields.get("Features", ""))]
    return "\n".join(parts)


def _package(package: Path | None) -> Path:
    return Path(package if package is not None else _cache._PKG).resolve()


def host_key(package: Path | None = None) -> str:
    """Hash of the package directory and of this CPU (part of the marker's name)."""
    h = hashlib.sha256(f"{_package(package)}\0{_cpu()}".encode())
    return h.hexdigest()[:16]


def marker_path(cache: Path | None = None, package: Path | None = None) -> Path:
    """The marker of ``package``'s kernels in ``cache`` (default :func:`_cache.cache_dir`)."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    return cache / f"warm-{host_key(package)}.json"


def _stamps(package: Path) -> dict[str, list[int]]:
    """(mtime_ns, size) of every kernel source (numba's own staleness test)."""
    out = {}
    for f in _cache.kernel_sources(package):
        st = f.stat()
        out[f.relative_to(package).as_posix()] = [st.st_mtime_ns, st.st_size]
    return out


def write(info: Mapping[str, Any], cache: Path | None = None,
          package: Path | None = None) -> Path:
    """Record that ``cache`` holds every kernel of ``package`` (call after compiling
    them all); ``info`` is kept in the marker.  Written atomically."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    package = _package(package)
    index = sorted(p.relative_to(cache).as_posix() for p in cache.rglob("*.nbi"))
    marker = {"format": _FORMAT, "package": str(package), "cpu": _cpu(),
              "sources": _stamps(package), "index_files": index, "info": dict(info)}
    path = marker_path(cache, package)
    write_text_atomic(path, json.dumps(marker, indent=1, sort_keys=True) + "\n")
    return path


def read(cache: Path | None = None, package: Path | None = None) -> dict[str, Any] | None:
    """The marker's ``info`` if the marker is valid for ``package`` on this machine
    (same directory, CPU, kernel sources' stamps; every index file still there),
    else None.  A missing, unreadable or foreign marker is None, never an error."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    package = _package(package)
    path = marker_path(cache, package)
    try:
        marker = json.loads(path.read_text(encoding="utf-8"))
        valid = (marker["format"] == _FORMAT and marker["package"] == str(package)
                 and marker["cpu"] == _cpu() and marker["sources"] == _stamps(package)
                 and marker["index_files"]
                 and all(os.path.isfile(cache / f) for f in marker["index_files"]))
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return dict(marker["info"], marker=str(path)) if valid else None
