"""``armswing plan`` in-process: writes the plan and its figure; one-line errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from armswing.cli import main
from armswing.fslip import Plan


def test_plan_command_writes_plan_and_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "nas"
    rc = main(["plan", "--arms", "off", "--height", "0.15", "--distance", "0.1", "--out", str(out)])
    assert rc == 0
    plan = Plan.load(out / "plan.json")
    assert not plan.arm_swing and plan.height_m == 0.15 and plan.distance_m == 0.1
    png = (out / "plan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    printed = capsys.readouterr().out
    assert "planned NAS jump h = 0.15 m, d = 0.1 m" in printed


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--height", "-1"], "armswing: error: jump height_m = -1.0 must be > 0"),
        (["--height", "nan"], "armswing: error: jump height_m = nan must be a finite number"),
        (["--height", "1.5"], "armswing: error: jump height 1.5 m is out of reach"),
    ],
)
def test_plan_command_bad_input_is_one_line(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bad"
    rc = main(["plan", *args, "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1
    assert not (out / "plan.json").exists()


def test_plan_command_refuses_a_file_as_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "file.txt"
    target.write_text("x")
    assert main(["plan", "--out", str(target)]) == 2
    assert "is a file; expected a directory to write the plan into" in capsys.readouterr().err
