"""Regenerate src/passivewalk/_generated.py from the sympy derivation (``--check`` to compare).

The derivation itself lives in ``passivewalk.model.derivation``.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from passivewalk.model.derivation import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
