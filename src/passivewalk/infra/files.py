"""The one atomic-write helper of every file the workflow writes.

:func:`atomic_write` yields a hidden temporary path beside the target
(``.<name>.<pid>.tmp``: a leading dot and no ``.parquet`` ending, so
``pyarrow.dataset`` and ``*.parquet`` globs ignore it; with ``keep_suffix``
``.<stem>.<pid>.tmp<suffix>``, for writers that choose a format by the
ending -- matplotlib, Pillow), and on success
fsyncs it and renames it over the target.  A reader, or a rerun after a kill,
sees either no file or the complete one.  Stale temporary files of earlier,
killed writers are removed first; on failure nothing partial is left, and an
``OSError`` (e.g. a full disk) names the file.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any, Iterator, Sequence

__all__ = ["atomic_files", "atomic_write", "write_text_atomic", "tmp_name", "canonical_json"]


def tmp_name(path: str | os.PathLike, keep_suffix: bool = False) -> Path:
    """The temporary name :func:`atomic_write` writes ``path`` under:
    ``.<name>.<pid>.tmp``, or with ``keep_suffix`` ``.<stem>.<pid>.tmp<suffix>``."""
    path = Path(path)
    if keep_suffix:
        return path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def _unlink(p: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        p.unlink()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_files(paths: Sequence[str | os.PathLike], *, keep_suffix: bool = False
                 ) -> Iterator[list[Path]]:
    """``with atomic_files(outs) as tmps: write(tmps)`` -- every ``outs[i]`` appears
    complete (renamed from ``tmps[i]``) once the block succeeds, or not at all."""
    paths = [Path(p) for p in paths]
    tmps = [tmp_name(p, keep_suffix) for p in paths]
    for p in paths:
        p.parent.mkdir(parents=True, exist_ok=True)
        pattern = f".{p.stem}.*.tmp{p.suffix}" if keep_suffix else f".{p.name}.*.tmp"
        for stale in p.parent.glob(pattern):
            _unlink(stale)
    try:
        yield tmps
        for t in tmps:
            _fsync(t)
        for t, p in zip(tmps, paths):
            os.replace(t, p)
    except BaseException as exc:
        for t in tmps:
            _unlink(t)
        if isinstance(exc, OSError):
            where = ", ".join(map(str, paths))
            raise OSError(exc.errno, f"cannot write {where}: {exc.strerror or exc}; "
                          "no partial file was left, the previous file (if any) is unchanged"
                          ) from exc
        raise
    for parent in {p.parent for p in paths}:
        with contextlib.suppress(OSError):  # make the rename itself durable
            _fsync(parent)


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, *, keep_suffix: bool = False) -> Iterator[Path]:
    """``with atomic_write(out) as tmp: write(tmp)`` -- ``out`` appears complete or
    not at all (:func:`atomic_files` of one file)."""
    with atomic_files([path], keep_suffix=keep_suffix) as (tmp,):
        yield tmp


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def canonical_json(obj: Any) -> str:
    """Deterministic JSON (sorted keys, no spaces, floats by repr, no NaN)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)
