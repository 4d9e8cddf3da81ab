"""The package's layers: imports point downwards only, and no module imports itself back.

Ranks (a module may import only modules of its own rank or lower):
infrastructure (``infra``) 0, ``model`` 1,
``solvers`` 2, ``analyses`` 3, ``study`` 4, ``presentation`` 5, ``jobs`` 6, the
CLI (``cli``, ``__main__``) 7.  The package's ``__init__`` is the public facade
over model, solvers and analyses: as an import target it has rank 3, and its
own imports are not checked.  Imports are read statically
(:mod:`passivewalk.infra.fingerprint`), function-local ones included, for both
checks: a cycle through a function-local import is still two modules that need
each other (the code of one belongs in the other or below both).
"""

from __future__ import annotations

import pytest

from passivewalk.infra.fingerprint import PACKAGE_ROOT, imports_of

RANKS = {"infra": 0, "model": 1, "solvers": 2, "analyses": 3,
         "study": 4, "presentation": 5, "jobs": 6, "cli": 7, "__main__": 7}
FACADE_RANK = 3


def _modules() -> list[str]:
    out = []
    for p in sorted(PACKAGE_ROOT.rglob("*.py")):
        parts = p.relative_to(PACKAGE_ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append(".".join(("passivewalk", *parts)))
    return out


def rank(module: str) -> int:
    parts = module.split(".")
    if len(parts) == 1:
        return FACADE_RANK
    if parts[1] not in RANKS:
        raise AssertionError(f"{module}: in no layer; add its folder to RANKS (and the README)")
    return RANKS[parts[1]]


def upward_imports() -> list[str]:
    bad = []
    for m in _modules():
        if m == "passivewalk":
            continue
        for t in sorted(imports_of(m)):
            if rank(t) > rank(m):
                bad.append(f"{m} (rank {rank(m)}) imports {t} (rank {rank(t)})")
    return bad


def cycles() -> list[list[str]]:
    graph = {m: sorted(imports_of(m, lazy=True)) for m in _modules()}
    found, state, stack = [], {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for t in graph.get(m, []):
            if state.get(t) == 1:
                found.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m)
    return found


def test_every_module_is_in_a_layer():
    mods = _modules()
    assert len(mods) > 30
    for m in mods:
        rank(m)


def test_no_upward_import():
    assert upward_imports() == []


def test_no_circular_import():
    assert cycles() == []


def test_the_checks_can_fail(tmp_path, monkeypatch):
    """An upward import and two cycles (one through a function-local import), planted
    in a copy of four modules, are found."""
    import shutil
    import passivewalk.infra.fingerprint as F
    root = tmp_path / "passivewalk"
    shutil.copytree(PACKAGE_ROOT, root, ignore=shutil.ignore_patterns("__pycache__"))
    (root / "model" / "names.py").write_text("from passivewalk.jobs import grid\n")
    (root / "jobs" / "grid.py").write_text("import passivewalk.model.names\n")
    # a cycle through an import inside a function, within one layer
    (root / "solvers" / "reference.py").write_text("import passivewalk.solvers.options\n")
    (root / "solvers" / "options.py").write_text(
        "def f():\n    if True:\n        from passivewalk.solvers import reference\n")
    monkeypatch.setattr(F, "PACKAGE_ROOT", root)
    monkeypatch.setattr(F.module_path, "__defaults__", (root,))
    monkeypatch.setattr(F.imports_of, "__defaults__", (root,))
    monkeypatch.setitem(globals(), "PACKAGE_ROOT", root)
    assert "passivewalk.model.names (rank 1) imports passivewalk.jobs.grid (rank 6)" \
        in upward_imports()
    found = cycles()
    assert any(c[0] == c[-1] and "passivewalk.model.names" in c for c in found)
    assert any(set(c) == {"passivewalk.solvers.reference", "passivewalk.solvers.options"}
               for c in found)


@pytest.mark.parametrize("module, expected, absent", [
    ("passivewalk.jobs.grid", "passivewalk.study.fanout", "passivewalk.analyses.basin"),
    ("passivewalk.jobs.basin", "passivewalk.analyses.basin", "passivewalk.presentation.figures"),
    ("passivewalk.jobs.figures", "passivewalk.presentation.figures", "passivewalk.jobs.grid"),
])
def test_job_closures(module, expected, absent):
    """What the per-job fingerprints rest on: each job family's import closure."""
    from passivewalk.infra.fingerprint import closure
    c = closure(module)
    assert expected in c and absent not in c


def test_light_imports():
    """The workflow's Snakefile and the table-only jobs import neither numba nor
    pandas (~0.5 s each at every Snakemake start and in every such job), and the
    package's facade still gives every public name."""
    import subprocess
    import sys
    code = ("import sys\n"
            "import passivewalk, passivewalk.study.plan, passivewalk.jobs.registry\n"
            "import passivewalk.jobs.aggregate, passivewalk.presentation.manifest\n"
            "print(sorted(m for m in ('numba', 'pandas', 'scipy', 'matplotlib') if m in sys.modules))\n"
            "names = [n for n in passivewalk.__all__ if getattr(passivewalk, n) is None]\n"
            "print(names, 'numba' in sys.modules, 'Walker' in dir(passivewalk))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    light, full = out.stdout.splitlines()
    assert light == "[]"
    assert full == "[] True True"          # the public names import the solvers on use
    # The warm_cache job's module and the registry that runs it: not even numpy or
    # pyarrow on import (the job imports numba only when it runs: solvers.warmup).
    code = ("import sys\n"
            "import passivewalk.jobs.registry, passivewalk.jobs.warm\n"
            "print(sorted(m for m in ('numpy', 'numba', 'pyarrow', 'pandas', 'scipy', 'jsonschema')"
            " if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        import passivewalk
        passivewalk.nonexistent
