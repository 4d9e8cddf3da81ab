"""The marker of a filled compile cache: "every kernel is on disk, for these sources here".

The workflow's first job (``warm_cache``) compiles, or loads, every kernel before
any other job starts, so that no two processes compile into one numba cache at
once (numba 0.68 can then leave an index pointing at another signature's code).
Once it has, :func:`write` leaves a marker in the cache directory, and a later
``warm_cache`` job that finds a valid marker (:func:`read`) need not import numba
at all: ~0.01 s instead of ~0.65 s in the job, and no numba process to start and
end, on the critical path of every study.

A marker must not outlive what numba would find.  numba (``numba/core/caching.py``)
looks a kernel up in a subdirectory named by the sha1 of its source directory's
absolute path as imported (symbolic links not resolved), in an index named
``<module>.<function>-<line>.py<major><minor><abiflags>.nbi``, stamped with the
sha256 of the source, under a key holding the CPU (LLVM's name and features, or
``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES``), with the code in ``.nbc`` files
beside the index.  So the marker's file name holds a hash of the package
directory as imported, of this CPU (/proc/cpuinfo), of the Python version tag and
of numba's two CPU settings; the marker lists the index files of this package
directory and Python version, and :func:`read` requires each of them, with at
least one data file, still there.  The sources' content is the cache directory's
own name (:func:`passivewalk.infra.cache.source_hash`); the marker also records each
kernel source's modification time and size and is invalid once either changes
(stricter than numba 0.68, which only hashes the content: a checkout that
rewrites a file unchanged costs one warming, and an older numba that stamped
by time is covered too).  ``.numba_config.yaml`` files are not looked at.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any, Mapping

from passivewalk.infra import cache as _cache
from passivewalk.infra.files import write_text_atomic

__all__ = ["host_key", "marker_path", "write", "read"]

#: Bumped when the marker's content changes meaning.
_FORMAT = 2


def _cpu() -> str:
    """What identifies this CPU to numba's cache (model and feature flags), and
    numba's own CPU settings."""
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
             fields.get("flags", fields.get("Features", "")),
             "NUMBA_CPU_NAME=" + os.environ.get("NUMBA_CPU_NAME", ""),
             "NUMBA_CPU_FEATURES=" + os.environ.get("NUMBA_CPU_FEATURES", "")]
    return "\n".join(parts)


def _python_tag() -> str:
    """numba's Python tag in cache file names, e.g. ``py311``."""
    return "py%d%d%s" % (sys.version_info[0], sys.version_info[1], getattr(sys, "abiflags", ""))


def _package(package: Path | None) -> Path:
    """The package directory as imported (absolute, symbolic links kept: numba's
    cache subdirectories are named by that path)."""
    if package is None:
        package = Path(os.path.dirname(_cache.__file__)).parent
    return Path(os.path.abspath(package))


def host_key(package: Path | None = None) -> str:
    """Hash of the package directory, this CPU and the Python tag (the marker's name)."""
    h = hashlib.sha256(f"{_package(package)}\0{_cpu()}\0{_python_tag()}".encode())
    return h.hexdigest()[:16]


def marker_path(cache: Path | None = None, package: Path | None = None) -> Path:
    """The marker of ``package``'s kernels in ``cache`` (default :func:`_cache.cache_dir`)."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    return cache / f"warm-{host_key(package)}.json"


def _stamps(package: Path) -> dict[str, list[int]]:
    """(mtime_ns, size) of every kernel source."""
    out = {}
    for f in _cache.kernel_sources(package):
        st = f.stat()
        out[f.relative_to(package).as_posix()] = [st.st_mtime_ns, st.st_size]
    return out


def _subdir(source: Path) -> str:
    """numba's cache subdirectory of a source file (``get_suitable_cache_subpath``)."""
    parent = os.path.dirname(os.path.abspath(source))
    return f"{os.path.basename(parent)}_{hashlib.sha1(parent.encode()).hexdigest()}"


def _index_files(cache: Path, package: Path) -> list[str]:
    """The index files of ``package``'s kernel sources for this Python, relative to
    ``cache``."""
    tag = _python_tag()
    out = []
    for f in _cache.kernel_sources(package):
        sub = cache / _subdir(f)
        out += [p.relative_to(cache).as_posix() for p in sub.glob(f"{f.stem}.*.{tag}.nbi")]
    return sorted(out)


def _present(cache: Path, index: str) -> bool:
    """The index file and at least one data file of it are there."""
    p = cache / index
    return p.is_file() and any(p.parent.glob(glob.escape(p.name[:-len(".nbi")]) + ".*.nbc"))


def write(info: Mapping[str, Any], cache: Path | None = None,
          package: Path | None = None) -> Path:
    """Record that ``cache`` holds every kernel of ``package`` (call after compiling
    them all); ``info`` is kept in the marker.  Written atomically."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    package = _package(package)
    marker = {"format": _FORMAT, "package": str(package), "cpu": _cpu(),
              "python": _python_tag(), "sources": _stamps(package),
              "index_files": _index_files(cache, package), "info": dict(info)}
    path = marker_path(cache, package)
    write_text_atomic(path, json.dumps(marker, indent=1, sort_keys=True) + "\n")
    return path


def read(cache: Path | None = None, package: Path | None = None) -> dict[str, Any] | None:
    """The marker's ``info`` if the marker is valid for ``package`` on this machine
    (same directory, CPU, Python, kernel sources' stamps; every index file, with a
    data file, still there), else None.  A missing, unreadable or foreign marker is
    None, never an error."""
    cache = Path(cache) if cache is not None else _cache.cache_dir()
    package = _package(package)
    path = marker_path(cache, package)
    try:
        marker = json.loads(path.read_text(encoding="utf-8"))
        valid = (marker["format"] == _FORMAT and marker["package"] == str(package)
                 and marker["cpu"] == _cpu() and marker["python"] == _python_tag()
                 and marker["sources"] == _stamps(package)
                 and marker["index_files"]
                 and all(_present(cache, f) for f in marker["index_files"]))
        info = dict(marker["info"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return dict(info, marker=str(path)) if valid else None
