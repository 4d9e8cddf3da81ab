"""Code fingerprints: which source a result depends on, found by reading imports.

A job's result depends on the module its function lives in and on every
passivewalk module that module imports, transitively.  :func:`closure` finds
that set statically: it parses each module's source (``ast``, nothing is
imported or run) and follows every ``import passivewalk.x`` / ``from
passivewalk.x import y`` statement -- at module level and inside functions
(a lazy import is still code the job may run) -- plus, for each module, the
``__init__`` of every package above it (Python runs those on import).
:func:`fingerprint` is ``<version>+<sha256[:16]>`` of the closure's paths and
sources and of the numba version (the compiled kernels are numba's output).

So a change to a module changes the fingerprint of exactly the jobs that
import it, directly or not: the workflow passes each rule its job's
fingerprint as ``params: code=...`` (Snakemake's params rerun trigger), and
each output file records it as ``code_hash`` in its metadata.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import sys
from pathlib import Path
from typing import Any, Iterator

from passivewalk.infra.cache import numba_version
from passivewalk.infra.memo import DiskMemo


__all__ = ["PACKAGE_ROOT", "module_path", "imports_of", "closure", "fingerprint", "save_parsed"]

_PKG = "passivewalk"
#: The package's source directory.
PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def module_path(name: str, root: Path = PACKAGE_ROOT) -> Path | None:
    """Source file of module ``name`` ('passivewalk.x.y'), or None if not in the package."""
    parts = name.split(".")
    if parts[0] != _PKG:
        return None
    base = root.joinpath(*parts[1:])
    for p in (base.with_suffix(".py"), base / "__init__.py"):
        if p.is_file():
            return p
    return None


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts))]


def imports_of(name: str, root: Path = PACKAGE_ROOT, *, lazy: bool = True) -> set[str]:
    """The package modules that module ``name`` imports (statically; with ``lazy``
    also the imports inside functions)."""
    path = module_path(name, root)
    if path is None:
        raise ModuleNotFoundError(f"{name}: not a module of {root}")
    st = path.stat()
    # Parsing is the cost (a workflow computes ~25 closures over the same ~60
    # modules): memoised per file version, so an edited file is parsed again.
    return set(_imports(name, Path(root), lazy, str(path), st.st_mtime_ns, st.st_size))


def _statements(body: list) -> Iterator[ast.stmt]:
    """Every statement in ``body``, nested ones (in functions, classes, if/try/with
    blocks) included; expressions are not entered (an import is a statement), which
    keeps the generated equations' huge expression trees out of the walk."""
    todo = list(reversed(body))
    while todo:
        node = todo.pop()
        yield node
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            children = getattr(node, name, None)
            if isinstance(children, list):
                todo.extend(reversed([c for c in children if isinstance(c, ast.AST)]))


def _disk_name() -> str:
    """The parse memo's file: the Python version and a hash of this module's own
    source in its name, so that a change of the parser starts a new file."""
    own = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
    return f"imports-py{sys.version_info[0]}{sys.version_info[1]}-{own}.json"


def _well_formed(entry: Any) -> bool:
    """A memo entry as :func:`_parsed` writes it: ``[[level, module, [names]], ...]``."""
    return isinstance(entry, list) and all(
        isinstance(e, list) and len(e) == 3 and isinstance(e[0], int)
        and isinstance(e[1], str) and isinstance(e[2], list)
        and all(isinstance(n, str) for n in e[2]) for e in entry)


#: Parsed import statements on disk, by the sha256 of a module's source (parsing is
#: ~0.2 s of every Snakemake start; reading and hashing the sources ~0.01 s).
_PARSED = DiskMemo(_disk_name, valid=_well_formed)


def save_parsed() -> None:
    """Write the parsed statements found since the last save (also done at exit)."""
    _PARSED.save()


def _parsed(data: bytes, path: Path, lazy: bool) -> list:
    """The import statements of a module's source: ``[level, module, [names]]`` (level
    -1: ``import a, b``), from the disk cache or parsed."""
    key = hashlib.sha256(data + (b"\0lazy" if lazy else b"\0top")).hexdigest()
    hit = _PARSED.get(key)           # None also for a damaged entry: parsed again
    if hit is not None:
        return hit
    tree = ast.parse(data.decode("utf-8"), str(path))
    out: list = []
    for node in (_statements(tree.body) if lazy else iter(tree.body)):
        if isinstance(node, ast.Import):
            out.append([-1, "", [a.name for a in node.names]])
        elif isinstance(node, ast.ImportFrom):
            out.append([node.level, node.module or "", [a.name for a in node.names]])
    _PARSED.put(key, out)
    return out


@functools.lru_cache(maxsize=None)
def _imports(name: str, root: Path, lazy: bool, path_s: str, mtime_ns: int,
             size: int) -> frozenset[str]:
    path = Path(path_s)
    is_pkg = path.name == "__init__.py"
    out: set[str] = set()
    for level, module, names in _parsed(path.read_bytes(), path, lazy):
        if level < 0:
            targets = list(names)
        else:
            if level:
                pkg = name.split(".")
                pkg = pkg[: len(pkg) - level + (1 if is_pkg else 0)]
                mod = ".".join(pkg + ([module] if module else []))
            else:
                mod = module
            # `from passivewalk.x import y`: the submodule x.y if there is one, else x
            targets = [f"{mod}.{a}" if module_path(f"{mod}.{a}", root) else mod for a in names]
        for t in targets:
            if t.split(".")[0] == _PKG and module_path(t, root) is not None:
                out.add(t)
    out.discard(name)
    return frozenset(out)


def closure(*names: str, root: Path = PACKAGE_ROOT) -> tuple[str, ...]:
    """Every package module that importing ``names`` may run, sorted."""
    seen: set[str] = set()
    todo = list(names)
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        todo.extend(_parents(n))
        todo.extend(imports_of(n, root))
    return tuple(sorted(seen))


@functools.lru_cache(maxsize=None)
def _fingerprint(names: tuple[str, ...], root: Path) -> str:
    # numba's version is part of every fingerprint (the kernels are numba's
    # output); read from its metadata, as importing numba costs ~0.5 s
    h = hashlib.sha256(f"numba {numba_version()}\0".encode())
    for n in closure(*names, root=root):
        p = module_path(n, root)
        h.update(n.encode() + b"\0" + p.read_bytes() + b"\0")
    version = _version(root)
    return f"{version}+{h.hexdigest()[:16]}"


def _version(root: Path) -> str:
    for node in ast.parse((root / "__init__.py").read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "__version__":
            return str(ast.literal_eval(node.value))
    return "unknown"


def fingerprint(*names: str, root: Path = PACKAGE_ROOT) -> str:
    """``<version>+<sha256[:16]>`` of the sources of :func:`closure` of ``names`` and
    of the numba version."""
    return _fingerprint(tuple(sorted(names)), Path(root))
