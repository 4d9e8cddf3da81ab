"""HTML helpers of the report and the context its captions read from (package-private).

Formatting of numbers, escaped tables, data URIs, each file's provenance, and
:class:`_Context`: the plan of the report's config, cached frames and the
files the report cites.  See :mod:`passivewalk.presentation.report`.
"""

from __future__ import annotations

import base64
import hashlib
import html
import math
import os
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import pandas as pd

from passivewalk.model.names import SYMBOLS, UNITS
from passivewalk.study.dataset import read_metadata, read_table
from passivewalk.study.plan import load_plan

_MIME = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml",
         ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}


def _e(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _num(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return format(v, fmt)


def _count(v: Any) -> str:
    """An integer count (pandas gives floats for integer columns with nulls)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return str(int(v))


def _pct(v: Any) -> str:
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) \
        else f"{100 * v:.1f} %"


def _sym(name: str) -> str:
    return SYMBOLS.get(name, name)


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _rel(path: str, base: Path) -> str:
    """``path`` (relative to the working directory) relative to the report's directory."""
    return Path(os.path.relpath(Path(path).resolve(), base.resolve())).as_posix()


_MD_KEYS = ("kind", "study", "config_hash", "basin_hash", "rays_hash", "package_version",
            "code_hash", "git_commit", "git_dirty")


def file_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """Size, sha256 and, for Parquet files, the provenance stored in the file."""
    p = Path(path)
    out: dict[str, Any] = {"path": str(path), "bytes": p.stat().st_size, "sha256": _sha256(p)}
    if p.suffix == ".parquet":
        md = read_metadata(p)
        out.update({k: md[k] for k in _MD_KEYS if k in md})
        if "tolerances" in md:
            out["tolerances"] = md["tolerances"]
    return out


def _data_uri(path: Path) -> str:
    mime = _MIME.get(path.suffix.lower())
    if mime is None:
        raise ValueError(f"{path}: cannot embed a {path.suffix} file as an image")
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def _table(header: Sequence[str] | None, rows: Iterable[Sequence[Any]], *, left: int = 1,
           cls: str = "") -> str:
    """An HTML table; the first ``left`` columns are left-aligned.  Cells are
    escaped unless they are ``_Raw``."""
    def cell(tag, i, v):
        c = ' class="l"' if i < left else ""
        return f"<{tag}{c}>{v if isinstance(v, _Raw) else _e(v)}</{tag}>"
    head = ("<thead><tr>" + "".join(cell("th", i, h) for i, h in enumerate(header))
            + "</tr></thead>\n") if header else ""
    body = "\n".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>"
                     for r in rows)
    c = f' class="{cls}"' if cls else ""
    return f'<div class="wide"><table{c}>{head}<tbody>\n{body}\n</tbody></table></div>'


class _Raw(str):
    """Already-escaped HTML."""


# --- the report ----------------------------------------------------------------------

class _Context:
    """Caches of what the captions read, and the files the report references."""

    def __init__(self, manifest: Mapping[str, Any], base: Path):
        self.manifest = manifest
        self.base = base
        self.config = manifest.get("config") or {}
        plan = load_plan(self.config)
        self.studies = plan.studies
        self.gaits = plan.gaits
        self.files: dict[str, dict[str, Any]] = {}      # path -> provenance, in order
        self._frames: dict[str, Any] = {}
        self.n_fig = 0
        self.n_tab = 0

    def frame(self, path: str):
        if path not in self._frames:
            if path.endswith(".csv"):
                self._frames[path] = pd.read_csv(path)
            else:
                self._frames[path] = read_table(path).to_pandas()
        return self._frames[path]

    def meta(self, path: str) -> dict:
        return read_metadata(path)

    def register(self, path: str) -> str:
        """Anchor of ``path`` in the provenance table (provenance computed once)."""
        if path not in self.files:
            self.files[path] = file_provenance(path)
            self.files[path]["anchor"] = f"file-{len(self.files)}"
        return self.files[path]["anchor"]

    def link(self, path: str, text: str | None = None) -> str:
        return f'<a href="{_e(_rel(path, self.base))}">{_e(text or path)}</a>'

    def source_note(self, item: Mapping[str, Any]) -> str:
        """'Data: …; files: …' with each source's provenance in brief."""
        parts = []
        for src in item.get("sources", []):
            a = self.register(src)
            p = self.files[src]
            bits = []
            h = p.get("config_hash") or p.get("basin_hash") or p.get("rays_hash")
            if h:
                bits.append(f"config {h[:12]}")
            if p.get("package_version"):
                bits.append(f"passivewalk {p['package_version']}")
            if "git_commit" in p:
                bits.append(_commit(p.get("git_commit"), p.get("git_dirty")))
            if p.get("study") in self.studies:
                bits.append(f'<a href="#tol-{_e(p["study"])}">tolerances</a>')
            parts.append(f'{self.link(src)} (<a href="#{a}">sha256 {p["sha256"][:12]}</a>'
                         + "".join(f"; {b}" for b in bits) + ")")
        files = [it for it in (item.get("image"), item.get("table"), *item.get("files", []))
                 if it]
        for f in files:
            self.register(f)
        links = ", ".join(self.link(f, Path(f).suffix.lstrip(".").upper() or f) for f in files)
        note = ("Data: " + "; ".join(parts) + ". ") if parts else ""
        return f'<div class="provenance">{note}Files: {links}.</div>' if links else \
            f'<div class="provenance">{note}</div>'

    def figure(self, item: Mapping[str, Any], caption: str) -> str:
        self.n_fig += 1
        img = Path(item["image"])
        alt = f"{item['kind']} {item['name']}"
        return (f'<figure id="{_e(item["kind"])}-{_e(item["name"])}" class="{_e(item["kind"])}">'
                f'<img src="{_data_uri(img)}" alt="{_e(alt)}">'
                f"<figcaption><b>Figure {self.n_fig}.</b> {caption}"
                f"{self.source_note(item)}</figcaption></figure>")

    def table(self, item: Mapping[str, Any], caption: str, body: str) -> str:
        self.n_tab += 1
        return (f'<figure id="{_e(item["kind"])}-{_e(item["name"])}">'
                f"<figcaption><b>Table {self.n_tab}.</b> {caption}"
                f"{self.source_note(item)}</figcaption>{body}</figure>")

    def description(self, section: str, name: str) -> str:
        d = ((self.config.get(section) or {}).get(name) or {})
        return d.get("description", "") if isinstance(d, Mapping) else ""


def _commit(sha: str | None, dirty: bool | None) -> str:
    if not sha:
        return "git commit unknown"
    return f"commit {sha[:10]}" + (" + uncommitted changes" if dirty else
                                    (" (clean)" if dirty is False else ""))


def _axis_text(ax: Mapping[str, Any]) -> str:
    unit = UNITS.get(ax["param"], "")
    return (f"{_sym(ax['param'])} ∈ [{ax['start']:g}, {ax['stop']:g}]"
            f"{' ' + unit if unit else ''} ({ax['count']} values)")

