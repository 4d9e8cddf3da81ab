"""Write src/passivewalk/solvers/_dop853.py, the DOP853 tableau, from scipy's coefficients.

    python scripts/dop853_tableau.py            # rewrite the module
    python scripts/dop853_tableau.py --check    # exit 1 if the committed module differs

The integrator reads its coefficients from that small module instead of importing
``scipy.integrate`` (~0.4 s of every start).  Floats are written with ``repr``,
which round-trips exactly; ``tests/unit/model/test_generated.py`` checks both the regeneration
and that the arrays equal scipy's bit for bit.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as dc

TARGET = Path(__file__).resolve().parents[1] / "src" / "passivewalk" / "solvers" / "_dop853.py"
ARRAYS = ("A", "B", "C", "E3", "E5", "D")
INTS = ("N_STAGES", "N_STAGES_EXTENDED", "INTERPOLATOR_POWER")


def _literal(a: np.ndarray, indent: str) -> str:
    if a.ndim == 1:
        return "[" + ", ".join(repr(float(v)) for v in a) + "]"
    rows = (",\n" + indent + " ").join(_literal(r, indent + " ") for r in a)
    return "[" + rows + "]"


def generate() -> str:
    lines = [
        '"""Coefficients of the Dormand-Prince 8(5,3) method (DOP853), as in scipy.',
        "",
        "Written by scripts/dop853_tableau.py from ``scipy.integrate._ivp.dop853_coefficients``",
        "(Hairer, Norsett & Wanner, *Solving ODEs I*, II.10): do not edit.  A module of",
        "its own so that the integrator does not import scipy.integrate.",
        '"""',
        "",
        "import numpy as np",
        "",
    ]
    for n in INTS:
        lines.append(f"{n} = {int(getattr(dc, n))}")
    for n in ARRAYS:
        a = np.asarray(getattr(dc, n), dtype=np.float64)
        head = f"{n} = np.array("
        lines.append(head + _literal(a, " " * len(head)) + ")")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed module")
    ap.add_argument("--output", type=Path, default=TARGET)
    args = ap.parse_args(argv)
    text = generate()
    if args.check:
        if not args.output.exists() or args.output.read_text() != text:
            print(f"{args.output} is out of date: run scripts/dop853_tableau.py", file=sys.stderr)
            return 1
        print("DOP853 tableau is up to date")
        return 0
    args.output.write_text(text)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
