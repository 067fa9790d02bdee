"""The free-flyer layout of Pinocchio's ``q`` and ``v`` is written by name, not by number.

:mod:`armswing.robot.info` defines it once (``BASE_NQ``, ``BASE_NV``, ``JOINTS_Q``,
``JOINTS_V``, ...); everywhere else in ``src/armswing`` the literal forms ``[7:]``, ``[6:]``,
``[:7]``, ``[3:7]`` (also as the last index, ``J[2, 6:]``) and the offsets ``6 + `` / ``7 + ``
that open an index, a call, an argument or a right-hand side (``M[6 + i, j]``,
``np.empty(7 + nu)``, ``J[j, 6 + i]``, ``idx = 6 + np.flatnonzero(mask)``) are flagged. Strings and comments are not code and may keep the numbers.

Not scanned: ``robot/info.py`` (the definitions). A task's parameter row is named too, by
its module (``p[VELOCITY + a]``), so the tasks are scanned like the rest.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "armswing"
EXCLUDED = ("robot/info.py",)

# q[7:], v[6:], q[:7], q[3:7], J[2, 6:], x[:, 7:]
FREE_FLYER_SLICE = re.compile(r"\[(?:[^\[\]]*,\s*)?(?:7:|6:|:7|3:7)\s*\]")
# M[6 + i, j], q[7 + j], np.empty(7 + nu), np.zeros((6 + nu, n)), J[j, 6 + i],
# idx = 6 + np.flatnonzero(mask)
FREE_FLYER_OFFSET = re.compile(r"(?:(?P<name>\w*)\[|[(,=])\s*[67] \+ ")


def _code_lines(source: str) -> list[str]:
    """The lines of ``source`` with its strings and comments blanked (same line numbers)."""
    lines = source.splitlines()
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type not in (tokenize.STRING, tokenize.COMMENT):
            continue
        (row0, col0), (row1, col1) = token.start, token.end
        for row in range(row0, row1 + 1):
            line = lines[row - 1]
            start = col0 if row == row0 else 0
            end = col1 if row == row1 else len(line)
            lines[row - 1] = line[:start] + " " * (end - start) + line[end:]
    return lines


def free_flyer_literals(source: str) -> list[tuple[int, str]]:
    """``(line number, line)`` of each literal free-flyer index in the code of ``source``."""
    found = []
    original = source.splitlines()
    for number, line in enumerate(_code_lines(source), start=1):
        if FREE_FLYER_SLICE.search(line) or FREE_FLYER_OFFSET.search(line):
            found.append((number, original[number - 1].strip()))
    return found


def _scanned_files() -> list[Path]:
    files = []
    for path in sorted(SRC.rglob("*.py")):
        relative = path.relative_to(SRC).as_posix()
        if not any(relative == e or relative.startswith(e) for e in EXCLUDED):
            files.append(path)
    return files


def test_free_flyer_indices_are_named() -> None:
    files = _scanned_files()
    assert len(files) > 50  # the scan found the package
    hits = [
        f"{path.relative_to(SRC.parents[1])}:{number}: {line}"
        for path in files
        for number, line in free_flyer_literals(path.read_text(encoding="utf-8"))
    ]
    assert hits == [], (
        "literal free-flyer indices (use armswing.robot.info's BASE_NQ, BASE_NV, JOINTS_Q, "
        "JOINTS_V, ...):\n" + "\n".join(hits)
    )


def test_the_scan_flags_literals_in_code_only() -> None:
    flagged = [
        "q[7:] = angles",
        "rate = v[6:]",
        "base = q[:7]",
        "quaternion = q[3:7]",
        "jz = J[2, 6:]",
        "a = M[6 + i, j]",
        "b = q[7 + j]",
        "c = np.empty(7 + nu)",
        "d = np.zeros((6 + nu, n))",
        "e = J_s[j - nv, 6 + i]",
        "f = 6 + np.flatnonzero(mask)",
        "g = p[6 + a]",
    ]
    for line in flagged:
        assert free_flyer_literals(line + "\n") == [(1, line)], line
    passed = [
        "q[JOINTS_Q] = angles",
        "a = M[BASE_NV + i, j]",
        "x = q[16:]",
        "y = feet[i, 3:6]",
        "w = 3 * 6 + k",
        "s = f'{6 + n}'",
        '"""Rows [dynamics (6 + m_c)] of q[7:]."""',
        "t = 1  # q[7:] is the joints",
    ]
    for line in passed:
        assert free_flyer_literals(line + "\n") == [], line
