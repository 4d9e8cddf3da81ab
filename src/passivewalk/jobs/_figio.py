"""Saving figures atomically, and the figure that says why there is nothing to draw.

Only the figure jobs import this module (it loads matplotlib through
:mod:`passivewalk.presentation.figures`), so the computing jobs neither pay for
matplotlib nor depend on the figure code.
"""

from __future__ import annotations

import io
import textwrap
from pathlib import Path
from typing import Callable, Sequence

from matplotlib.figure import Figure
from PIL import Image

from passivewalk.infra.files import atomic_files, atomic_write
from passivewalk.jobs._common import log
from passivewalk.presentation.figures import save_figure

__all__ = ["figure_outputs", "save_figures", "message_figure", "save_message"]


def figure_outputs(outputs) -> tuple[list[Path], tuple[str, ...]]:
    """The outputs (stem.png, stem.svg, ...: one stem) and their formats."""
    outs = [Path(o) for o in ([outputs] if isinstance(outputs, (str, Path)) else outputs)]
    if not outs or len({o.with_suffix("") for o in outs}) != 1:
        raise ValueError(f"figure outputs must be one stem in several formats, got {outputs}")
    return outs, tuple(o.suffix.lstrip(".") for o in outs)


def save_figures(outputs, draw: Callable[[Path, tuple[str, ...]], Sequence]) -> list[Path]:
    """``draw(stem, formats)`` writes stem.<format> and returns the paths (as the
    :mod:`passivewalk.presentation.figures` functions do), under the hidden
    temporary names of :func:`passivewalk.infra.files.atomic_files`, renamed onto the
    outputs once all are written: no partial figure is left."""
    outs, formats = figure_outputs(outputs)
    with atomic_files(outs, keep_suffix=True) as tmps:
        written = [Path(w) for w in draw(tmps[0].with_suffix(""), formats)]
        if written != tmps:
            raise RuntimeError(f"expected figure files {tmps}, got {written}")
    for o in outs:
        log.info("wrote %s (%d bytes)", o, o.stat().st_size)
    return outs


def message_figure(title: str, text: str) -> Figure:
    """A small figure with ``title`` and ``text`` (wrapped)."""
    fig = Figure(figsize=(6.4, 2.0))
    fig.text(0.5, 0.75, title, ha="center", va="center", fontsize=11)
    fig.text(0.5, 0.38, textwrap.fill(text, 90), ha="center", va="center", fontsize=8)
    return fig


def save_message(outputs, title: str, text: str) -> list[Path]:
    """A figure that only says why there is nothing to draw (e.g. no seed gait);
    a GIF output (an animation) gets one still frame."""
    log.warning("%s: %s", title, text)
    outs, formats = figure_outputs(outputs)
    if formats == ("gif",):
        buf = io.BytesIO()
        message_figure(title, text).savefig(buf, format="png", dpi=80)
        with atomic_write(outs[0], keep_suffix=True) as tmp:
            Image.open(io.BytesIO(buf.getvalue())).convert("P").save(tmp, format="GIF")
        return outs
    return save_figures(outs, lambda stem, fmts: save_figure(message_figure(title, text),
                                                             stem, fmts))
