"""Bad options and values: one line on stderr naming what was wrong and what would be
right, exit code 2, no usage (src/armswing/cli/__init__.py, OneLineParser); --help unchanged."""

from __future__ import annotations

import pytest

from armswing.cli import main


def parse_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> list[str]:
    """The stderr lines of a command line argparse refuses (its exit code must be 2)."""
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    return captured.err.splitlines()


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (
            ["jump", "--height", "abc"],
            "armswing jump: --height: 'abc' is not a number or 'highest'; give a number or "
            "'highest' in metres, e.g. --height 0.15",
        ),
        (
            ["jump", "--ground-height", "low", "--out", "x"],
            "armswing jump: --ground-height: 'low' is not a number; give a number in metres "
            "(height of the floor)",
        ),
        (
            ["hop", "--count", "2.5", "--out", "x"],
            "armswing hop: --count: '2.5' is not a whole number; give a whole number "
            "(jumps in the series)",
        ),
        (
            ["compare", "--seeds", "x", "--out", "x"],
            "armswing compare: --seeds: 'x' is not a whole number; give a whole number, "
            "e.g. --seeds 5",
        ),
        (
            ["robot", "reach", "--distance", "far"],
            "armswing robot reach: --distance: 'far' is not a number; give a number in metres, "
            "e.g. --distance 0",
        ),
        (
            ["jump", "--arms", "maybe", "--out", "x"],
            "armswing jump: --arms: invalid choice: 'maybe' (choose from 'on', 'off'); "
            "see 'armswing jump --help'",
        ),
        (
            ["jump"],
            "armswing jump: the following arguments are required: --out; "
            "see 'armswing jump --help'",
        ),
    ],
)
def test_a_bad_value_is_one_line_and_exit_2(
    argv: list[str], line: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert parse_error(argv, capsys) == [line]


def test_help_is_argparses_own(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["jump", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: armswing jump [-h] [--arms {on,off}] [--height M]")
    assert "--height M" in text and "motion height h: CoM apex" in text


def test_python_dash_m_armswing_is_the_command() -> None:
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "armswing", "--version"], capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stdout.startswith("armswing ")
