"""The HTML report of a workflow run (``results/report.html``).

:func:`build_report` writes one HTML file that opens offline: the images are
embedded as data URIs (PNG, GIF), the tables are inline, and links to the SVG
figures and the data files are relative to the report (they work while the
report stays in ``results/``).  Every figure and table has a caption whose
numbers are read from the data files it was drawn from, and a *Provenance*
section lists, for every file the report used, its size and sha256 and, for
Parquet files, the provenance stored in it (kind, study, config hash, package
version, code hash, git commit and dirty flag), besides the tolerances of every
study, the config (and its hash) and the command.  The manifest the report was
built from, with that provenance, is embedded as JSON
(``<script type="application/json" id="passivewalk-manifest">``), so the
report can be rebuilt and checked by a program.

The manifest (built by the workflow, ``workflow/rules/common.smk``) is a
mapping: ``command`` (str), ``config_file`` (str or None), ``config`` (the
resolved workflow config) and ``items``, a list of mappings with ``kind``
(reproduction, stability_map, gait, eigenvalues, decay, animation, basin_slice,
rays, basin_summary), ``name``, ``image`` or ``table`` (a path), ``files``
(further outputs, e.g. the SVG) and ``sources`` (the data files it came from).
Paths are relative to the working directory.

Plain Python string templating (:class:`string.Template`, :func:`html.escape`);
no dependencies beyond the package's.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import html
import json
import re
import math
import os
from html.parser import HTMLParser
from pathlib import Path
from string import Template
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from passivewalk import __version__

__all__ = ["REPORT_FORMAT", "KINDS", "SECTIONS", "config_source", "file_provenance",
           "render_report", "build_report", "run_report", "manifest_of", "check_report"]

#: Version of the report's layout and of its embedded manifest.
REPORT_FORMAT = 1

#: Item kinds, by section (in the report's order).
SECTIONS = (
    ("reproduction", "Reproduction of the paper", ("reproduction",)),
    ("stability", "Stability maps", ("stability_map",)),
    ("gait", "The gait", ("gait", "eigenvalues", "decay", "animation")),
    ("basins", "Basins of attraction", ("basin_summary", "basin_slice", "rays")),
)
KINDS = tuple(k for _, _, kinds in SECTIONS for k in kinds)

_MIME = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml",
         ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}
# Rates as d./dt: combining dots (φ̇) vanish in many fonts.
_SYM = {"phi": "φ", "psi": "ψ", "theta_st": "θ_st", "theta_sw": "θ_sw", "dphi": "dφ/dt",
        "dpsi": "dψ/dt", "dtheta_st": "dθ_st/dt", "dtheta_sw": "dθ_sw/dt", "alpha": "α"}
_UNITS = {"phi": "rad", "psi": "rad", "theta_st": "rad", "theta_sw": "rad", "alpha": "rad",
          "W": "l", "R1": "l", "R2": "l", "Xcm": "l", "Ycm": "l", "Zcm": "l"}

_PAGE = Template("""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>$title</title>
<style>
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       max-width: 1150px; padding: 1em 2em 4em; color: #222; line-height: 1.45; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
figure { margin: 1.5em 0; padding: 0.8em; border: 1px solid #e3e3e3; border-radius: 4px; }
figure img { max-width: 100%; height: auto; display: block; margin: 0 auto; }
figure.gait img { max-width: 760px; } figure.eigenvalues img { max-width: 520px; }
figure.decay img { max-width: 680px; }
figcaption { font-size: 0.92em; margin-top: 0.6em; }
.provenance { font-size: 0.85em; color: #555; margin-top: 0.4em; }
table { border-collapse: collapse; font-size: 0.88em; margin: 0.6em 0; }
table.files { font-size: 0.78em; } table.files td { white-space: nowrap; }
th, td { border: 1px solid #ddd; padding: 2px 7px; text-align: right; }
th { background: #f3f3f3; } td.l, th.l { text-align: left; }
.bad { color: #b2182b; font-weight: bold; } .ok { color: #1a9850; }
code, pre { font-size: 0.88em; background: #f6f6f6; }
pre { padding: 0.6em; overflow-x: auto; max-height: 28em; }
nav ol { columns: 2; } .wide { overflow-x: auto; }
</style>
</head>
<body>
<header>
<h1>$title</h1>
<p>$subtitle</p>
</header>
<nav><h2>Contents</h2><ol>
$toc
</ol></nav>
$sections
<script type="application/json" id="passivewalk-manifest">$manifest_json</script>
</body>
</html>
""")


# --- small helpers -----------------------------------------------------------------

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
    return _SYM.get(name, name)


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _rel(path: str, base: Path) -> str:
    """``path`` (relative to the working directory) relative to the report's directory."""
    return Path(os.path.relpath(Path(path).resolve(), base.resolve())).as_posix()


def config_source(config: Mapping[str, Any], path: str | None = None) -> str | None:
    """The config file's path (default ``config/config.yaml``) if the resolved
    workflow config is that file's content (no ``--config`` overrides), else None
    (the report then says so; the resolved config is in the report either way)."""
    from passivewalk.configio import DEFAULT_CONFIG, ConfigFileError, load_config_yaml
    path = path or DEFAULT_CONFIG
    try:
        return path if load_config_yaml(path) == dict(config) else None
    except ConfigFileError:
        return None


_MD_KEYS = ("kind", "study", "config_hash", "basin_hash", "rays_hash", "package_version",
            "code_hash", "git_commit", "git_dirty")


def file_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """Size, sha256 and, for Parquet files, the provenance stored in the file."""
    from passivewalk.dataset import read_metadata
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
        from passivewalk import study as S
        self.manifest = manifest
        self.base = base
        self.config = manifest.get("config") or {}
        self.studies = S.load_studies(self.config)
        self.gaits = S.load_gaits(self.config, self.studies)
        self.files: dict[str, dict[str, Any]] = {}      # path -> provenance, in order
        self._frames: dict[str, Any] = {}
        self.n_fig = 0
        self.n_tab = 0

    def frame(self, path: str):
        if path not in self._frames:
            if path.endswith(".csv"):
                import pandas as pd
                self._frames[path] = pd.read_csv(path)
            else:
                from passivewalk.dataset import read_table
                self._frames[path] = read_table(path).to_pandas()
        return self._frames[path]

    def meta(self, path: str) -> dict:
        from passivewalk.dataset import read_metadata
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
    unit = _UNITS.get(ax["param"], "m l²" if ax["param"].startswith("I") else "")
    return (f"{_sym(ax['param'])} ∈ [{ax['start']:g}, {ax['stop']:g}]"
            f"{' ' + unit if unit else ''} ({ax['count']} values)")


# --- one function per kind: HTML of the item ------------------------------------------

def _reproduction(ctx: _Context, item) -> str:
    df = ctx.frame(item["table"])
    rows = []
    for r in df.itertuples(index=False):
        ok = bool(r.ok) if not isinstance(r.ok, str) else r.ok == "True"
        rows.append([_sym(r.quantity) if r.quantity != "max_abs_eigenvalue" else "max|λ|",
                     f"{r.paper:.7f}", f"{r.ours:.10f}", f"{r.difference:+.2e}",
                     f"{r.bound:.0e}", _Raw('<span class="ok">yes</span>' if ok else
                                            '<span class="bad">NO</span>')])
    n_ok = int(sum(bool(x) if not isinstance(x, str) else x == "True" for x in df["ok"]))
    preset = str(df["preset"].iloc[0]) if len(df) else ""
    cap = (f"The gait of study <b>{_e(item['name'])}</b> beside the published one (preset "
           f"{_e(preset)}: Coleman, Garcia, Mombaur &amp; Ruina 2001): q* (post-heelstrike "
           "state, rad and rad/√(l/g)), the step period τ* (√(l/g)) and the largest "
           "eigenvalue modulus max|λ|.  The paper prints q* and τ* to 5 decimals and max|λ| "
           f"to 7; the bounds are those of <code>passivewalk.analyses.reproduce</code>.  "
           f"<b>{n_ok} of {len(df)}</b> quantities agree within their bounds.")
    body = _table(["quantity", "paper", "passivewalk", "difference", "bound", "within"], rows)
    return ctx.table(item, cap, body)


def _stability_map(ctx: _Context, item) -> str:
    src = item["sources"][0]
    df = ctx.frame(src)
    study = ctx.studies[item["name"]]
    a, b = study.axes
    ok = df["status"] == "ok"
    n, n_ok, n_stable = len(df), int(ok.sum()), int(df["stable"].sum())
    bad = df.loc[~ok, "status"].value_counts()
    scuffed = int((ok & (df["min_clearance"] <= 0)).sum())
    desc = ctx.description("studies", item["name"])
    best = ""
    if n_stable:
        s = df[df["stable"]].sort_values("max_abs_eigenvalue").iloc[0]
        best = (f"  The most stable gait: max|λ| = {s.max_abs_eigenvalue:.4f} at "
                f"{_sym(a.param)} = {s[a.param]:.4g}, {_sym(b.param)} = {s[b.param]:.4g}.")
    from passivewalk.model.parameters import get_preset
    pre = get_preset(study.seed.preset).params.as_dict()
    cap = (f"Stability map of study <b>{_e(item['name'])}</b>"
           f"{' (' + _e(desc) + ')' if desc else ''}: the largest eigenvalue modulus "
           "max|λ| of the step map's Jacobian (diverging colours centred at 1: blue stable, "
           "red unstable), the step period τ* and the least swing-foot clearance over "
           f"{_e(_axis_text(a.as_dict()))} × {_e(_axis_text(b.as_dict()))}.  Of {n} grid "
           f"points, <b>{n_ok}</b> have a gait and <b>{n_stable}</b> are stable (outlined in "
           "black: max|λ| &lt; 1, clearance &gt; 0 and normal force &gt; 0)"
           + (f"; {scuffed} gaits scuff mid-swing (clearance ≤ 0, followed past the scuff)"
              if scuffed else "")
           + (f"; {n - n_ok} have none (grey, hatched: "
              + ", ".join(f"{_e(k)} {v}" for k, v in bad.items()) + ")" if n > n_ok else "")
           + f".{best}  ★: the paper's gait ({_sym(a.param)} = {pre[a.param]:g}, "
           f"{_sym(b.param)} = {pre[b.param]:g}).")
    return ctx.figure(item, cap)


def _seed(ctx: _Context, item) -> dict:
    df = ctx.frame(item["sources"][0])
    return df.iloc[0].to_dict()


def _gait(ctx: _Context, item) -> str:
    rec = _seed(ctx, item)
    g = ctx.gaits[item["name"]]
    if rec["status"] != "ok":
        cap = (f"No Fig. 2 for study <b>{_e(item['name'])}</b>: no seed gait "
               f"({_e(rec['status'])}: {_e(rec['reason'])}).")
        return ctx.figure(item, cap)
    cap = (f"The paper's Fig. 2 for the gait of study <b>{_e(item['name'])}</b>: a gait cycle "
           f"of {g.steps} steps (in the first the left leg is the stance leg).  (a) The "
           "swing-leg angle from the slope normal, θ_sw + θ_st − π (stance pitch θ_st dashed); "
           "(b) the swing-foot clearance, positive between collisions (least "
           f"{rec['min_clearance']:.4f} l over a step); (c) heading φ and bank ψ of the real, "
           "un-mirrored walker: more steer than lean.  Dotted lines: heelstrikes.  Step period "
           f"τ* = {rec['period']:.5f} √(l/g); least normal force on the stance foot "
           f"{rec['min_normal_force']:.4f} m g.")
    return ctx.figure(item, cap)


def _eigenvalues(ctx: _Context, item) -> str:
    rec = _seed(ctx, item)
    study = ctx.studies[item["name"]]
    if rec["status"] != "ok" or rec.get("eig_re_0") is None \
            or not np.isfinite(rec.get("eig_re_0", np.nan)):
        return ctx.figure(item, f"No eigenvalues for study <b>{_e(item['name'])}</b>: "
                                f"{_e(rec['status'])}: {_e(rec['reason'])}.")
    from passivewalk.dataset import N_EIG
    ev = [complex(rec[f"eig_re_{k}"], rec[f"eig_im_{k}"]) for k in range(N_EIG)]
    shown, seen = [], set()
    for z in ev:
        if z.imag < 0 and (round(z.real, 12), round(-z.imag, 12)) in seen:
            continue
        seen.add((round(z.real, 12), round(z.imag, 12)))
        if abs(z) < 1e-9:
            shown.append(f"0 (|λ| = {abs(z):.1e})")
        elif abs(z.imag) > 1e-12:
            shown.append(f"{z.real:.4f} ± {abs(z.imag):.4f}i")
        else:
            shown.append(f"{z.real:.4f}")
    rho = rec["max_abs_eigenvalue"]
    ref = ""
    if not study.seed.changes:
        from passivewalk.model.parameters import get_preset
        pub = get_preset(study.seed.preset).max_abs_eigenvalue
        ref = f" (published {pub:.7f}, difference {rho - pub:+.1e}; dotted circle)"
    cap = (f"Eigenvalues of the step map's Jacobian at the gait of study "
           f"<b>{_e(item['name'])}</b> in the complex plane, with the unit circle and the "
           f"circle of radius max|λ| = <b>{rho:.7f}</b>{ref}: every eigenvalue is inside the "
           f"unit circle, so the gait is {'asymptotically stable' if rho < 1 else 'UNSTABLE'}"
           f".  Eigenvalues (|λ| largest first): {_e(', '.join(shown))}.  One is 0 to "
           "rounding: the Poincaré section removes one dimension.")
    return ctx.figure(item, cap)


def _decay(ctx: _Context, item) -> str:
    src = item["sources"][0]
    md = ctx.meta(src)
    df = ctx.frame(src)
    rho = md.get("max_abs_eigenvalue")
    rates = md.get("late_rates", {})
    curves = []
    for lab, d in df.groupby("label", sort=False):
        last = d.iloc[-1]
        status = "" if last["status"] in ("ok", "start") else f", {last['status']}"
        curves.append(f"{_e(lab)} ({len(d) - 1} steps{_e(status)}, late rate "
                      f"{_num(rates.get(lab), '.3f')} per step)")
    cap = (f"Decay of perturbations of the gait of study <b>{_e(item['name'])}</b> "
           "(<code>passivewalk.analyses.basin.perturbation_decay</code>; each perturbation is put back "
           "on the Poincaré section, then iterated): the max-norm distance to q* after each "
           "step, semilog, with C·max|λ|<sup>n</sup> fitted through the second half of each curve "
           f"(dashed), max|λ| = {_num(rho, '.4f')}.  Curves: {'; '.join(curves)}.  The late "
           "rate is the mean contraction per step over the second half; after a transient it "
           "approaches max|λ| (oscillating: the leading eigenvalues are a complex pair).")
    return ctx.figure(item, cap)


def _animation(ctx: _Context, item) -> str:
    from PIL import Image
    g = ctx.gaits[item["name"]]
    path = Path(item["image"])
    with Image.open(path) as im:
        frames, (w, h) = getattr(im, "n_frames", 1), im.size
    cap = (f"The gait of study <b>{_e(item['name'])}</b> walking "
           f"(<code>passivewalk.presentation.animation.animate_walker</code>): {g.animation_steps} steps at "
           f"{g.fps} frames per second, one step per second ({frames} frames, {w}×{h} px, "
           f"{path.stat().st_size / 1e6:.2f} MB).  Left leg blue, right leg red; outboard "
           "masses on struts; footprints of past heelstrikes; the slope drawn with gravity "
           "vertical.")
    return ctx.figure(item, cap)


def _summary_row(ctx: _Context, item, kind: str) -> dict | None:
    for src in item["sources"]:
        if Path(src).name == "summary.parquet":
            df = ctx.frame(src)
            hit = df[(df["kind"] == kind) & (df["name"] == item["name"])]
            if len(hit):
                return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                        for k, v in hit.iloc[0].to_dict().items()}
    return None


def _basin_slice(ctx: _Context, item) -> str:
    md = ctx.meta(item["sources"][0])
    s = _summary_row(ctx, item, "slice")
    if s is None:       # no summary file: the same numbers from the slice itself
        from passivewalk.study import basin_summary_rows
        s = basin_summary_rows([item["sources"][0]], [])[0]
    solve_for = _sym(md.get("settings", {}).get("solve_for", "theta_sw"))
    fell = json.loads(s["fell_by_status"] or "{}")
    cap = (f"Basin slice <b>{_e(item['name'])}</b> of the gait of study "
           f"<b>{_e(md.get('study', ''))}</b>: {_e(s['description'])} (offsets added to q*, "
           f"every cell put back on the Poincaré section by solving for {solve_for} and iterated "
           f"up to {_count(s['n_steps'])} steps).  Converged (max-norm distance to q* &lt; "
           f"{_num(s['conv_tol'], '.2g')}): <b>{_pct(s['converged_fraction'])}</b> "
           f"({_count(s['n_converged'])} of {_count(s['n'])} cells; "
           f"{_pct(s['converged_fraction_valid'])} of the valid ones); fell {_count(s['n_fell'])}"
           + (" (" + ", ".join(f"{_e(k)} {v}" for k, v in fell.items()) + ")" if fell else "")
           + f"; still walking {_count(s['n_walking'])}; invalid {_count(s['n_invalid'])}.  "
           "Steps to converge: "
           f"median {_num(s['steps_median'], '.0f')}, max {_count(s['steps_max'])}.  Left: "
           "outcome of every cell; right: steps to converge; ★ the fixed point.")
    return ctx.figure(item, cap)


def _rays(ctx: _Context, item) -> str:
    md = ctx.meta(item["sources"][0])
    s = _summary_row(ctx, item, "rays") or {**md["summary"], **md["settings"],
                                             "n": md["summary"]["n_rays"]}
    r = md["rays"]
    from passivewalk.study import RaySpec
    n_batches = RaySpec.from_dict(r).n_batches
    bounded = s.get("bounded_by")
    bounded = json.loads(bounded) if isinstance(bounded, str) else (bounded or {})
    cap = (f"Basin radii of the gait of study <b>{_e(md.get('study', ''))}</b> along "
           f"<b>{r['k']} random rays</b> (set {_e(item['name'])}: directions from seed "
           f"{r['seed']}, {n_batches} jobs of up to {r['batch_size']} rays, "
           f"{r['n_samples']} samples up to r_max = {r['r_max']:g} then {r['n_bisect']} "
           f"bisections; each point iterated up to {_count(s.get('n_steps'))} steps, converged "
           f"at a max-norm distance &lt; {_num(s.get('conv_tol'), '.2g')}).  The radius is in "
           "units of each coordinate's excursion over a step "
           f"(r = 0.1: 10 %).  Median <b>{_num(s.get('radius_median'), '.3f')}</b>, mean "
           f"{_num(s.get('radius_mean'), '.3f')}, min {_num(s.get('radius_min'), '.3f')} "
           f"({_num(s.get('radius_maxnorm_min'), '.2g')} in state units, max norm), quartiles "
           f"{_num(s.get('radius_q25'), '.3f')} / {_num(s.get('radius_q75'), '.3f')}, max "
           f"{_num(s.get('radius_max'), '.3f')}; {_count(s.get('n_censored'))} censored "
           "(converged at every sample, radius ≥ r_max), "
           f"{_count(s.get('n_not_star_shaped'))} not star-shaped; "
           "bounded by " + (", ".join(f"{_e(k)} {v}" for k, v in bounded.items()
                                      if k != "censored") or "–")
           + f".  {_pct(s.get('converged_fraction'))} of the regular samples converge.  Left: "
           "histogram; middle: empirical CDF; right: rank correlation of each |direction "
           "component| with the radius.")
    return ctx.figure(item, cap)


def _basin_summary(ctx: _Context, item) -> str:
    df = ctx.frame(item["table"])
    slices = df[df["kind"] == "slice"]
    rays = df[df["kind"] == "rays"]
    parts = []
    if len(slices):
        parts.append(_table(
            ["slice", "study", "cells", "converged", "converged fraction", "of valid cells",
             "fell", "walking", "invalid", "median steps", "conv_tol", "n_steps"],
            [[r.name, r.study, _count(r.n), _count(r.n_converged), _pct(r.converged_fraction),
              _pct(r.converged_fraction_valid), _count(r.n_fell), _count(r.n_walking),
              _count(r.n_invalid), _num(r.steps_median, ".0f"), _num(r.conv_tol, ".2g"),
              _count(r.n_steps)]
             for r in slices.itertuples(index=False)], left=2))
    if len(rays):
        parts.append(_table(
            ["ray set", "study", "rays", "median", "mean", "min", "q25", "q75", "max",
             "min (state units)", "censored", "not star-shaped", "samples converged"],
            [[r.name, r.study, _count(r.n), _num(r.radius_median, ".4f"),
              _num(r.radius_mean, ".4f"),
              _num(r.radius_min, ".4f"), _num(r.radius_q25, ".4f"), _num(r.radius_q75, ".4f"),
              _num(r.radius_max, ".4f"), _num(r.radius_maxnorm_min, ".3g"),
              _count(r.n_censored), _count(r.n_not_star_shaped), _pct(r.converged_fraction)]
             for r in rays.itertuples(index=False)], left=2))
    cap = ("The basins in numbers (<code>results/basins/summary.parquet</code>): for each "
           "slice the fraction of cells that converge to the gait, for each ray set the "
           "statistics of the basin radius (in units of the gait's per-coordinate "
           "excursions; censored rays enter at r_max).  The paper: “simple numerical probes "
           "show … a small but non-infinitesimal basin of attraction”.")
    return ctx.table(item, cap, "\n".join(parts))


_RENDER = {"reproduction": _reproduction, "stability_map": _stability_map, "gait": _gait,
           "eigenvalues": _eigenvalues, "decay": _decay, "animation": _animation,
           "basin_slice": _basin_slice, "rays": _rays, "basin_summary": _basin_summary}


# --- provenance -------------------------------------------------------------------------

def _provenance(ctx: _Context, run: Mapping[str, Any]) -> str:
    out = ["<h3>This report</h3>", _table(None, [
        ["command", _Raw(f"<code>{_e(run['command'])}</code> in the directory holding "
                         "<code>results/</code>")],
        ["config", _Raw(f"<code>{_e(run['config_file'])}</code>" if run["config_file"] else
                        "not <code>config/config.yaml</code> as is (--config); resolved "
                        "config below")],
        ["config sha256", _Raw(f"<code>{run['config_hash']}</code> (canonical JSON of the "
                               "resolved config below)")],
        ["passivewalk", f"{run['package_version']} (solver code {run['code_hash']})"],
        ["git", _commit(run["git_commit"], run["git_dirty"])
         + (f" (full: {run['git_commit']})" if run["git_commit"] else "")],
        ["report format", str(REPORT_FORMAT)],
    ], left=2)]
    commits = {(p.get("git_commit"), p.get("git_dirty")) for p in ctx.files.values()
               if "git_commit" in p}
    if len(commits) > 1:
        out.append('<p class="bad">The data files were written from different code: '
                   + "; ".join(_e(_commit(c, d)) for c, d in sorted(commits, key=str))
                   + ".</p>")
    elif any(d for _, d in commits):
        out.append('<p class="bad">The data files were written with uncommitted changes in '
                   "the working tree (git_dirty): the commit alone does not reproduce them."
                   "</p>")
    # Tolerances of every study (from the files, i.e. what the numbers were computed with).
    tol_rows, seen = [], set()
    fields: list[str] = []
    for p in ctx.files.values():
        st, tol = p.get("study"), p.get("tolerances")
        if st and tol and st not in seen:
            seen.add(st)
            fields = fields or list(tol)
            tol_rows.append((st, p.get("config_hash", ""), tol))
    if tol_rows:
        out.append("<h3>Tolerances</h3><p>Solver settings of every study, as stored in its "
                   "files (<code>passivewalk.study.SolverSettings</code>): integration "
                   "rtol/atol, step limits, Newton and continuation tolerances.  Basin "
                   "convergence tolerances (max norm) and step counts are in the basin "
                   "tables above.</p>")
        out.append(_table(["study", "config hash", *fields],
                          [[_Raw(f'<span id="tol-{_e(st)}">{_e(st)}</span>'), h[:12],
                            *[tol.get(f) for f in fields]] for st, h, tol in tol_rows],
                          left=2))
    out.append("<h3>Files</h3><p>Every file this report shows or was computed from: size, "
               "sha256 and the provenance stored in Parquet files (kind, study, config hash, "
               "passivewalk version, solver-code hash, git commit and dirty flag at the time "
               "the file was written).</p>")
    rows = []
    for path, p in ctx.files.items():
        h = p.get("config_hash") or ""
        extra = p.get("basin_hash") or p.get("rays_hash") or ""
        git = ""
        if "git_commit" in p:
            git = (p.get("git_commit") or "unknown")[:10] + (" dirty" if p.get("git_dirty")
                                                             else "")
        rows.append([_Raw(f'<span id="{p["anchor"]}">{ctx.link(path)}</span>'),
                     p.get("kind", ""), p.get("study", ""), p["bytes"],
                     _Raw(f'<code title="{p["sha256"]}">{p["sha256"][:16]}</code>'),
                     h[:12] + (f" / {extra[:12]}" if extra else ""),
                     p.get("code_hash", ""), git])
    out.append(_table(["file", "kind", "study", "bytes", "sha256", "config / spec hash",
                       "passivewalk + code hash", "git commit"], rows, left=3, cls="files"))
    out.append("<h3>Config</h3><p>The resolved workflow config (descriptions included; each "
               "study's config hash covers its seed, grid and solver settings only).</p>")
    out.append(f"<pre>{_e(json.dumps(run['config'], indent=2, sort_keys=True))}</pre>")
    return "\n".join(out)


def manifest_of(html_text: str) -> dict[str, Any]:
    """The manifest (with the run's provenance) embedded in a report's HTML."""
    start = html_text.index('<script type="application/json" id="passivewalk-manifest">')
    start = html_text.index(">", start) + 1
    end = html_text.index("</script>", start)
    return json.loads(html_text[start:end])


def render_report(manifest: Mapping[str, Any], output_dir: str | os.PathLike) -> str:
    """The report's HTML for ``manifest`` (see the module docstring); links relative
    to ``output_dir``, paths in the manifest relative to the working directory."""
    from passivewalk.dataset import config_hash, git_info
    from passivewalk.study import code_fingerprint
    unknown = sorted({it["kind"] for it in manifest["items"]} - set(KINDS))
    if unknown:
        raise ValueError(f"report: unknown item kind(s) {unknown}; known: {', '.join(KINDS)}")
    ctx = _Context(manifest, Path(output_dir))
    sections, toc = [], []
    for sid, title, kinds in SECTIONS:
        items = [it for it in manifest["items"] if it["kind"] in kinds]
        items.sort(key=lambda it: kinds.index(it["kind"]))
        if not items:
            continue
        n = len(toc) + 1
        toc.append(f'<li><a href="#{sid}">{_e(title)}</a></li>')
        body = "\n".join(_RENDER[it["kind"]](ctx, it) for it in items)
        sections.append(f'<section id="{sid}"><h2>{n}. {_e(title)}</h2>\n{body}\n</section>')
    git = git_info()
    run = {"command": manifest.get("command", "snakemake --cores 2"),
           "config_file": manifest.get("config_file"),
           "config": manifest.get("config", {}),
           "config_hash": config_hash(manifest.get("config", {})),
           "package_version": __version__, "code_hash": code_fingerprint(), **git}
    toc.append('<li><a href="#provenance">Provenance</a></li>')
    sections.append(f'<section id="provenance"><h2>{len(toc)}. Provenance</h2>\n'
                    f"{_provenance(ctx, run)}\n</section>")
    embedded = {"format": "passivewalk-report", "format_version": REPORT_FORMAT,
                "manifest": dict(manifest), "run": {k: v for k, v in run.items()
                                                    if k != "config"},
                "files": ctx.files}
    studies = ", ".join(ctx.studies)
    subtitle = (f"Stability of the passive-dynamic walker of Coleman, Garcia, Mombaur &amp; "
                f"Ruina, “Prediction of stable walking for a toy that cannot stand”, Phys. Rev. "
                f"E 64, 022901 (2001).  Studies: {_e(studies)}.  passivewalk {_e(__version__)}, "
                f"{_e(_commit(git['git_commit'], git['git_dirty']))}; config sha256 "
                f"<code>{run['config_hash'][:16]}</code>; made by <code>{_e(run['command'])}"
                "</code>.  Every number below is read from the data files listed under "
                '<a href="#provenance">Provenance</a>.')
    return _PAGE.substitute(
        title="passivewalk report", subtitle=subtitle, toc="\n".join(toc),
        sections="\n".join(sections),
        manifest_json=json.dumps(embedded, sort_keys=True, indent=1).replace("</", "<\\/"))


class _Checker(HTMLParser):
    VOID = {"meta", "img", "br", "hr", "link", "input", "wbr", "source"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.imgs, self.hrefs, self.ids, self.stack, self.problems = [], [], set(), [], []
        self.figures = self.captions = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            if a["id"] in self.ids:
                self.problems.append(f"duplicate id {a['id']!r}")
            self.ids.add(a["id"])
        if tag == "img":
            self.imgs.append(a.get("src") or "")
        if tag == "a" and a.get("href") is not None:
            self.hrefs.append(a["href"])
        self.figures += tag == "figure"
        self.captions += tag == "figcaption"
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.problems.append(f"</{tag}> closes <{self.stack[-1] if self.stack else ''}>")
        else:
            self.stack.pop()


_DATA_URI = re.compile(r"data:(image/(?:png|gif|jpeg|svg\+xml));base64,([A-Za-z0-9+/=]+)")
_MAGIC = {"image/png": b"\x89PNG\r\n\x1a\n", "image/gif": b"GIF8", "image/jpeg": b"\xff\xd8",
          "image/svg+xml": b"<"}


def check_report(path: str | os.PathLike) -> list[str]:
    """Problems of a report file ([] if none): every ``<img src>`` must be a data URI
    whose bytes are an image of its type, or a file that exists (relative to the
    report); every ``<a href>`` an anchor of the page or an existing file; tags
    balanced; every figure with a caption.  (It opens offline: no external URL.)"""
    path = Path(path)
    c = _Checker()
    c.feed(path.read_text(encoding="utf-8"))
    c.close()
    problems = list(c.problems)
    if c.stack:
        problems.append(f"unclosed tags {c.stack}")
    for src in c.imgs:
        m = _DATA_URI.fullmatch(src)
        if m:
            try:
                data = base64.b64decode(m.group(2), validate=True)
            except binascii.Error:
                problems.append(f"img: bad base64 in {src[:40]}...")
                continue
            if not data.startswith(_MAGIC[m.group(1)]):
                problems.append(f"img: data URI is not a {m.group(1)}: {src[:40]}...")
        elif re.match(r"[A-Za-z][A-Za-z0-9+.-]*:", src) or not (path.parent / src).is_file():
            problems.append(f"img: {src[:60]!r} is neither a data URI nor a local file")
    for href in c.hrefs:
        if href.startswith("#"):
            if href[1:] not in c.ids:
                problems.append(f"a: no element with id {href[1:]!r}")
        elif re.match(r"[A-Za-z][A-Za-z0-9+.-]*:", href) or not (path.parent / href).is_file():
            problems.append(f"a: {href!r} is not a local file")
    if c.figures != c.captions:
        problems.append(f"{c.figures} figures but {c.captions} captions")
    return problems


def build_report(manifest: Mapping[str, Any], output: str | os.PathLike) -> Path:
    """Write the report to ``output`` (atomically: a hidden temporary file, renamed)."""
    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    text = render_report(manifest, out.parent)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    return out


def _run_report(manifest: Mapping[str, Any], output: str, *, threads: int = 1) -> None:
    from passivewalk.study import log
    out = build_report(manifest, output)
    log.info("wrote %s (%d bytes, %d items)", out, out.stat().st_size, len(manifest["items"]))


def run_report(manifest: Mapping[str, Any], output: str, *, log_path: str | None = None,
               threads: int = 1) -> None:
    """Report job: :func:`build_report` with the job's logging (the workflow's entry point)."""
    from passivewalk.study import _job
    _job(_run_report)(manifest, output, log_path=log_path, threads=threads)
