"""Plain-text tables for terminal output, and the CLI's reproduction table."""

from __future__ import annotations

from passivewalk.analyses.gait import solve_gait
from passivewalk.analyses.reproduce import comparison_rows
from passivewalk.model.names import STATE_NAMES

__all__ = ["format_table", "reproduction_table"]


def format_table(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    line = "  ".join(h.ljust(w) for h, w in zip(header, widths))
    sep = "  ".join("-" * w for w in widths)
    body = ["  ".join(str(c).rjust(w) if i else str(c).ljust(w)
                      for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    return "\n".join([line, sep, *body])


def reproduction_table(preset: str = "coleman2001"):
    """The preset's gait solved (:func:`passivewalk.analyses.gait.solve_gait`) beside its
    published values: rows (:func:`passivewalk.analyses.reproduce.comparison_rows`)
    and a text table."""
    fp = solve_gait(preset).fixed_point
    ours = dict(zip(STATE_NAMES, fp.state), period=fp.period,
                max_abs_eigenvalue=fp.max_abs_eigenvalue)
    rows = comparison_rows(preset, ours, fp.success)
    text = format_table(
        ["quantity", "paper", "passivewalk", "difference", "bound", "ok"],
        [["max|lambda|" if r["quantity"] == "max_abs_eigenvalue" else r["quantity"],
          f"{r['paper']:.7f}", f"{r['ours']:.10f}", f"{r['difference']:+.2e}",
          f"{r['bound']:.0e}", "yes" if r["ok"] else "NO"] for r in rows])
    text += (f"\n\nstatus {fp.status}: {fp.reason}; residual {fp.residual:.2e}; "
             f"min clearance {fp.min_clearance:.6f}; min normal force {fp.min_normal_force:.4f}")
    return rows, text
