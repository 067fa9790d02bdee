"""Bad robot input gets a clear, one-line error naming the file, the field and what is expected."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from armswing.cli import main
from armswing.errors import ConfigError, RobotModelError
from armswing.robot.config import DEFAULT_ROBOT, ROBOTS_DIR
from armswing.robot.robot import load_robot

PURPLE_TOML = DEFAULT_ROBOT.read_text()
PURPLE_URDF = DEFAULT_ROBOT.parent / "purple.urdf"


def write_config(tmp_path: Path, text: str, model: str | None = None) -> Path:
    """A copy of Purple's config in tmp_path, with ``text`` edits, pointing at Purple's URDF."""
    model = model if model is not None else str(PURPLE_URDF)
    text = text.replace('model = "purple.urdf"', f'model = "{model}"')
    path = tmp_path / "robot.toml"
    path.write_text(text)
    return path


def test_missing_config_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"robot config '.*nope\.toml' does not exist"):
        load_robot(tmp_path / "nope.toml")


def test_missing_model_file(tmp_path: Path) -> None:
    path = write_config(tmp_path, PURPLE_TOML, model=str(tmp_path / "missing.urdf"))
    with pytest.raises(RobotModelError, match=r"robot model file '.*missing\.urdf' does not exist"):
        load_robot(path)


def test_model_file_of_wrong_kind(tmp_path: Path) -> None:
    path = write_config(tmp_path, PURPLE_TOML, model="robot.stl")
    with pytest.raises(ConfigError, match=r"field 'model' = 'robot\.stl' must be a URDF"):
        load_robot(path)


def test_unreadable_model_file(tmp_path: Path) -> None:
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'>")
    path = write_config(tmp_path, PURPLE_TOML, model=str(broken))
    with pytest.raises(RobotModelError, match=r"broken\.urdf' could not be read"):
        load_robot(path)


def test_unknown_frame(tmp_path: Path) -> None:
    path = write_config(
        tmp_path, PURPLE_TOML.replace('left_foot = "left_sole"', 'left_foot = "left_toe"')
    )
    with pytest.raises(
        RobotModelError,
        match=r"field 'frames\.left_foot' = 'left_toe' is not a frame of 'purple\.urdf'; frames are",
    ):
        load_robot(path)


def test_unknown_joint_in_arms(tmp_path: Path) -> None:
    text = PURPLE_TOML.replace('joints = ["left_shoulder_pitch"', 'joints = ["left_shoulder_yaw"')
    text = text.replace('swing_joints = ["left_shoulder_pitch", ', "swing_joints = [")
    path = write_config(tmp_path, text)
    with pytest.raises(
        RobotModelError,
        match=r"field 'arms\.joints' names unknown joint\(s\) \['left_shoulder_yaw'\]",
    ):
        load_robot(path)


def test_unknown_joint_in_posture(tmp_path: Path) -> None:
    path = write_config(
        tmp_path,
        PURPLE_TOML.replace(
            "[postures.crouch]\nleft_hip_pitch", "[postures.crouch]\nleft_hip_pich"
        ),
    )
    with pytest.raises(
        RobotModelError,
        match=r"field 'postures\.crouch' names unknown joint\(s\) \['left_hip_pich'\]",
    ):
        load_robot(path)


def test_wrong_type(tmp_path: Path) -> None:
    path = write_config(tmp_path, PURPLE_TOML.replace("friction = 0.8", 'friction = "high"'))
    with pytest.raises(
        ConfigError, match=r"field 'contact\.friction' must be a number, got 'high'"
    ):
        load_robot(path)


def test_missing_field(tmp_path: Path) -> None:
    path = write_config(tmp_path, PURPLE_TOML.replace('torso = "torso"\n', ""))
    with pytest.raises(ConfigError, match=r"field 'frames\.torso' is missing"):
        load_robot(path)


def test_bad_corners(tmp_path: Path) -> None:
    text = re.sub(r"corners_in_foot_m = .*\n", "corners_in_foot_m = [[0.1, 0.0]]\n", PURPLE_TOML)
    path = write_config(tmp_path, text)
    with pytest.raises(
        ConfigError, match=r"'contact\.corners_in_foot_m' must be a list of at least 3"
    ):
        load_robot(path)


def test_not_toml(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text("name = [unclosed\n")
    with pytest.raises(ConfigError, match=r"is not valid TOML"):
        load_robot(path)


def test_tilted_posture(tmp_path: Path) -> None:
    path = write_config(
        tmp_path, PURPLE_TOML.replace("left_ankle_pitch = -0.4", "left_ankle_pitch = -0.05", 1)
    )
    with pytest.raises(
        RobotModelError, match=r"posture 'standing' tilts sole 'left_sole' by 0\.3500 rad"
    ):
        load_robot(path)


def test_model_without_free_joint(tmp_path: Path) -> None:
    xml = (
        (ROBOTS_DIR / "minibiped" / "minibiped.xml")
        .read_text()
        .replace('<freejoint name="root"/>', "")
    )
    (tmp_path / "fixed.xml").write_text(xml)
    toml = (
        (ROBOTS_DIR / "minibiped" / "minibiped.toml")
        .read_text()
        .replace('model = "minibiped.xml"', 'model = "fixed.xml"')
    )
    (tmp_path / "robot.toml").write_text(toml)
    with pytest.raises(
        RobotModelError, match=r"is not a floating-base robot: expected a free joint"
    ):
        load_robot(tmp_path / "robot.toml")


def test_feet_on_one_leg_is_not_a_biped(tmp_path: Path) -> None:
    path = write_config(
        tmp_path, PURPLE_TOML.replace('right_foot = "right_sole"', 'right_foot = "left_shank"')
    )
    with pytest.raises(RobotModelError, match=r"must lie on two separate legs .* not a biped"):
        load_robot(path)


def test_missing_actuator_limits(tmp_path: Path) -> None:
    toml = (ROBOTS_DIR / "minibiped" / "minibiped.toml").read_text()
    toml = toml.replace(
        "peak_torque_nm = { default = 40.0, l_shoulder = 10.0, r_shoulder = 10.0 }\n", ""
    )
    toml = toml.replace(
        'model = "minibiped.xml"', f'model = "{ROBOTS_DIR / "minibiped" / "minibiped.xml"}"'
    )
    (tmp_path / "robot.toml").write_text(toml)
    with pytest.raises(RobotModelError, match=r"joint 'l_hip_r' has no finite peak_torque_nm"):
        load_robot(tmp_path / "robot.toml")


def test_cli_prints_one_line_and_exits_nonzero(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_config(tmp_path, PURPLE_TOML.replace('torso = "torso"', 'torso = "chest"'))
    assert main(["robot", "info", "--robot", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("armswing: error: ")
    assert "field 'frames.torso' = 'chest'" in lines[0]
    assert "Traceback" not in captured.err
