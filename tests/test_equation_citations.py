"""Every numbered equation of the paper, 1-37, is found by ``grep -rn "eq. (N)" src/``.

The README promises it: an equation's code is found by its number. Ranges ("eqs. (17)-(19)")
do not count; each number is written out where its code is.
"""

from __future__ import annotations

from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "armswing"
EQUATIONS = range(1, 38)  # the paper's numbered equations, counted in order (paper-notes)


def test_every_equation_is_cited_by_its_number() -> None:
    text = "\n".join(p.read_text(encoding="utf-8") for p in sorted(SRC.rglob("*.py")))
    missing = [n for n in EQUATIONS if f"eq. ({n})" not in text]
    assert missing == [], f"no 'eq. (N)' in src/ for N in {missing}"
