"""The README's Python API snippet runs as written, uses what it computes and shows a jump
that comes to rest; what it prints is what the README says it prints."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
SNIPPET_MARK = "Python API (see also `examples/jump.py`):"
PRINTS_MARK = "It prints"
RESULT_LINE = re.compile(
    r"jumped (?P<height>[0-9.]+) m high and (?P<distance>[0-9.]+) m far, "
    r"at rest (?P<rest>[0-9.]+) s after touch-down"
)
LENGTH_TOL_M = 0.002  # what the printed result may differ from the README's by
REST_TOL_S = 0.02


def code_block_after(text: str, mark: str) -> str:
    """The first fenced code block after ``mark`` in ``text``, without its fences."""
    rest = text[text.index(mark) :]
    match = re.search(r"```[a-z]*\n(.*?)```", rest, re.DOTALL)
    assert match is not None, f"no code block after {mark!r}"
    return match.group(1)


def test_the_readme_snippet_runs_and_prints_what_the_readme_says(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    text = README.read_text(encoding="utf-8")
    snippet = code_block_after(text, SNIPPET_MARK)
    expected = code_block_after(text, PRINTS_MARK).splitlines()
    monkeypatch.chdir(tmp_path)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(snippet, str(README), "exec"), {"__name__": "readme"})
    lines = printed.getvalue().splitlines()
    assert len(lines) == len(expected) == 2
    assert lines[0] == expected[0]  # the robot and the plan
    got, want = RESULT_LINE.fullmatch(lines[1]), RESULT_LINE.fullmatch(expected[1])
    assert got is not None and want is not None, lines[1]
    for key, tol in (("height", LENGTH_TOL_M), ("distance", LENGTH_TOL_M), ("rest", REST_TOL_S)):
        assert float(got[key]) == pytest.approx(float(want[key]), abs=tol), key
    result = json.loads((tmp_path / "runs" / "as" / "run.json").read_text())["result"]
    assert result["time_to_rest_s"] is not None and not result["fell"]
