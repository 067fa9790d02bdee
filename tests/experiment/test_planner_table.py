"""The jump config's ``[planner]`` table: the planner's settings, checked by name.

A setting given there reaches the planner of ``armswing plan``, ``jump`` and ``hop`` and a
sweep's cells; an unknown or bad one is one line naming it.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from armswing.cli import main
from armswing.errors import ConfigError
from armswing.experiment.config import JumpConfig, load_jump_config
from armswing.fslip.params import PlannerSettings
from armswing.planning import PLANNERS
from armswing.sweep.spec import cell_config, known_factors


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "jump.toml"
    path.write_text(text)
    return path


def test_the_table_sets_the_planner_settings(tmp_path: Path) -> None:
    config = load_jump_config(
        _write(tmp_path, "[jump]\nheight_m = 0.1\n[planner]\njoint_speed_fraction = 0.55\n")
    )
    assert config.planner_overrides == {"joint_speed_fraction": 0.55}
    assert config.planner == "fslip"  # the planner's name: the default
    assert config.planner_settings == PlannerSettings(joint_speed_fraction=0.55)
    assert JumpConfig().planner_settings == PlannerSettings()
    assert JumpConfig.from_dict(config.to_dict()) == config  # as run.json records it


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[planner]\nknotz = 3\n", r"unknown planner setting\(s\) \['planner.knotz'\]; known"),
        ("[planner]\njoint_speed_fraction = 1.5\n", "joint_speed_fraction = 1.5 must be in"),
        ("[planner]\njump_knots = 2\n", "jump_knots = 2 must be an integer >= 3"),
        (
            "[jump]\nplanner = { c1 = 2.0 }\n",
            r"'jump.planner' names the planner \(one of "
            + re.escape(str(list(PLANNERS)))
            + r"\); its settings are set in their own table \[planner\]$",
        ),
    ],
)
def test_bad_settings_are_refused_by_name(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_jump_config(_write(tmp_path, text))


def test_the_setting_reaches_the_planner(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The minibiped's 0.08 m jump plans within 0.7 of its knees' curve (the default), not
    within 0.55: the table's fraction is the one the planner used."""
    args = ["plan", "--robot", "minibiped", "--height", "0.08", "--distance", "0.05"]
    assert main([*args, "--out", str(tmp_path / "default"), "--quiet"]) == 0
    config = _write(tmp_path, "[planner]\njoint_speed_fraction = 0.55\n")
    rc = main([*args, "--config", str(config), "--out", str(tmp_path / "slow")])
    assert rc == 2
    assert "out of reach of the legs' joint speeds" in capsys.readouterr().err
    assert not (tmp_path / "slow").exists()


def test_planner_settings_are_sweep_factors() -> None:
    assert "planner.joint_speed_fraction" in known_factors()
    cell = cell_config(JumpConfig(), {"planner.joint_speed_fraction": 0.6}, "NAS", None)
    assert cell.planner_settings.joint_speed_fraction == 0.6 and cell.scenario == "NAS"
