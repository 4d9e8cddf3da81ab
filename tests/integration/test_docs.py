"""The user docs (README.md, docs/*.md) stand on their own in a clone.

* Nothing tracked cites the conventions file outside the repository: the
  conventions are docs/model.md (a clone has no shared folder beside it).
* docs/index.md lists every page of docs/, one line each, and every relative
  link in the docs points at a file that exists.
* No user doc tells history ("before this session", ...): history is in git.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = sorted((ROOT / "docs").glob("*.md"))
USER_DOCS = [ROOT / "README.md", *DOCS]

#: Spelled in pieces so that this file does not match itself.
OUTSIDE = ("MODEL" + ".md", ".." + "/shared")

#: Phrases that tell the story of the code instead of what it is.
HISTORY = [r"before this (session|round|change|branch)", r"(earlier|later) in this (session|round)",
           r"this morning", r"last session", r"this session", r"this round", r"once hoped",
           r"\bis now\b", r"\bnow (ends|holds|uses|takes|has)\b", r"\(was [~0-9]",
           r"an earlier version", r"\bused to\b"]


def tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
        names = [n for n in out.stdout.decode().split("\0") if n]
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / n for n in names if (ROOT / n).is_file()]


def test_nothing_cites_files_outside_the_repository():
    hits = []
    for path in tracked_files():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue                                   # binary (figures)
        for i, line in enumerate(text.splitlines(), 1):
            if any(s in line for s in OUTSIDE):
                hits.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not hits, "cite docs/model.md instead:\n" + "\n".join(hits)


def test_index_lists_every_page_once():
    index = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    listed = re.findall(r"^- \[[^\]]+\]\(([^)#]+)\)", index, flags=re.M)
    pages = {p.name for p in DOCS} - {"index.md"}
    assert sorted(listed) == sorted(pages), (sorted(set(pages) - set(listed)),
                                             sorted(set(listed) - set(pages)))


@pytest.mark.parametrize("doc", USER_DOCS, ids=lambda p: p.name)
def test_relative_links_exist(doc):
    text = doc.read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    missing = [ln for ln in links if not re.match(r"[a-z]+:", ln)
               and not (doc.parent / ln.split("#")[0]).exists()]
    assert not missing, missing


@pytest.mark.parametrize("doc", USER_DOCS, ids=lambda p: p.name)
def test_no_history_in_user_docs(doc):
    hits = [f"{doc.name}:{i}: {line.strip()}"
            for i, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1)
            for pat in HISTORY if re.search(pat, line, flags=re.I)]
    assert not hits, "history belongs in git:\n" + "\n".join(hits)


def test_history_check_finds_history():
    """The patterns catch the phrasing they are meant for."""
    samples = ["2 min 25 s before this session", "in this morning's runs", "not the 200x once hoped for",
               "the whole suite 166-190 s (was ~150 s)", "earlier in this round 1.69"]
    for s in samples:
        assert any(re.search(p, s, flags=re.I) for p in HISTORY), s
