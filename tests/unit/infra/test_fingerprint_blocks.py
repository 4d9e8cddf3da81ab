"""The fingerprint's import walker finds an import in every kind of block.

A scratch package has one module whose imports sit in each statement block Python
has (if / elif / else, for-else, while-else, try / except / except* / else /
finally, with, async with / for, match-case, class and function bodies, nested
functions); each imports a different module, so a block the walker does not enter
shows up as exactly that module missing.
"""

from __future__ import annotations

import textwrap

import pytest

from passivewalk.infra.fingerprint import closure, fingerprint, imports_of

BLOCKS = {
    "if_body": "if X:\n    import passivewalk.if_body\n",
    "elif_body": "if X:\n    pass\nelif Y:\n    import passivewalk.elif_body\n",
    "else_body": "if X:\n    pass\nelse:\n    from passivewalk import else_body\n",
    "elif_else": "if X:\n    pass\nelif Y:\n    pass\nelse:\n    from passivewalk import elif_else\n",
    "for_else": "for i in X:\n    pass\nelse:\n    from passivewalk.for_else import f\n",
    "while_else": "while X:\n    break\nelse:\n    import passivewalk.while_else\n",
    "try_body": "try:\n    import passivewalk.try_body\nexcept ImportError:\n    pass\n",
    "except_body": "try:\n    pass\nexcept ImportError:\n    import passivewalk.except_body\n",
    "try_else": "try:\n    pass\nexcept ImportError:\n    pass\nelse:\n"
                "    from . import try_else\n",
    "finally_body": "try:\n    pass\nfinally:\n    from .finally_body import g\n",
    "except_star": "try:\n    pass\nexcept* ValueError:\n    import passivewalk.except_star\n",
    "with_body": "with X:\n    import passivewalk.with_body\n",
    "match_case": "match X:\n    case 1:\n        import passivewalk.match_case\n"
                  "    case _:\n        pass\n",
    "class_body": "class C:\n    import passivewalk.class_body\n",
    "function_body": "def f():\n    import passivewalk.function_body\n",
    "method_in_class": "class D:\n    def m(self):\n        if X:\n            pass\n"
                       "        else:\n            import passivewalk.method_in_class\n",
    "nested_function": "def outer():\n    def inner():\n        with X:\n"
                       "            import passivewalk.nested_function\n",
    "async_body": "async def a():\n    async with X:\n        async for i in Y:\n"
                  "            import passivewalk.async_body\n",
}
TOP = "import passivewalk.top_level\n"


@pytest.fixture()
def pkg(tmp_path):
    root = tmp_path / "passivewalk"
    root.mkdir()
    (root / "__init__.py").write_text('__version__ = "0.0"\n')
    for name in [*BLOCKS, "top_level"]:
        (root / f"{name}.py").write_text("")
    (root / "subject.py").write_text(TOP + "\n".join(textwrap.dedent(b) for b in BLOCKS.values()))
    return root


def test_every_block_is_walked(pkg):
    found = imports_of("passivewalk.subject", pkg)
    missing = {f"passivewalk.{n}" for n in BLOCKS} - found
    assert not missing, f"imports not found in: {sorted(missing)}"
    assert found == {f"passivewalk.{n}" for n in [*BLOCKS, "top_level"]}


def test_top_level_only_without_lazy(pkg):
    assert imports_of("passivewalk.subject", pkg, lazy=False) == {"passivewalk.top_level"}


def test_closure_and_fingerprint_follow_an_else_block(pkg, tmp_path):
    names = closure("passivewalk.subject", root=pkg)
    assert "passivewalk.else_body" in names and "passivewalk" in names
    before = fingerprint("passivewalk.subject", root=pkg)
    # an edit of a module imported only inside an else: block changes the fingerprint
    (pkg / "else_body.py").write_text("x = 1\n")
    import passivewalk.infra.fingerprint as fpmod
    fpmod._fingerprint.cache_clear()
    assert fingerprint("passivewalk.subject", root=pkg) != before
