"""The paper's numbers beside ours: q*, step period, largest eigenvalue modulus."""

from __future__ import annotations

from passivewalk.presentation.cli_format import format_table
from passivewalk.analyses.gait import solve_gait
from passivewalk.model.parameters import get_preset

STATE_LABELS = ("phi", "psi", "theta_st", "theta_sw", "dphi", "dpsi", "dtheta_st", "dtheta_sw")

#: Acceptance bounds: the paper prints q* to 5 decimals, tau* to 5, max|lambda| to 7
#: (its own error estimate is 1e-7).
BOUNDS = {"state": 5e-5, "period": 2e-5, "max_abs_eigenvalue": 1e-6}


def reproduction_table(preset: str = "coleman2001"):
    """Rows (dicts: quantity, paper, ours, difference, bound, ok) and a text table."""
    pre = get_preset(preset)
    sol = solve_gait(preset)
    fp = sol.fixed_point
    rows = []
    for name, paper, ours in zip(STATE_LABELS, pre.state, fp.state):
        rows.append({"quantity": name, "paper": paper, "ours": float(ours),
                     "bound": BOUNDS["state"]})
    rows.append({"quantity": "period", "paper": pre.period, "ours": fp.period,
                 "bound": BOUNDS["period"]})
    rows.append({"quantity": "max|lambda|", "paper": pre.max_abs_eigenvalue,
                 "ours": fp.max_abs_eigenvalue, "bound": BOUNDS["max_abs_eigenvalue"]})
    for r in rows:
        r["difference"] = r["ours"] - r["paper"]
        r["ok"] = bool(fp.success and abs(r["difference"]) <= r["bound"])
    text = format_table(
        ["quantity", "paper", "passivewalk", "difference", "bound", "ok"],
        [[r["quantity"], f"{r['paper']:.7f}", f"{r['ours']:.10f}", f"{r['difference']:+.2e}",
          f"{r['bound']:.0e}", "yes" if r["ok"] else "NO"] for r in rows])
    text += (f"\n\nstatus {fp.status}: {fp.reason}; residual {fp.residual:.2e}; "
             f"min clearance {fp.min_clearance:.6f}; min normal force {fp.min_normal_force:.4f}")
    return rows, text
