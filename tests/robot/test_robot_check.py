"""``armswing robot check``: each problem a jump would hit is one line naming its config field.

Every test builds a broken copy of the minibiped or Purple config (and model) in tmp_path
and asserts the exact field of the problem reported (src/armswing/robot/check.py).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import mujoco
import pytest

from armswing.cli import main
from armswing.errors import ConfigError, RobotModelError
from armswing.robot.check import CHECKS, Problem, check_robot_config
from armswing.robot.config import ROBOTS_DIR, load_robot_config
from armswing.robot.mujoco_model import build_mujoco_model, build_mujoco_spec
from armswing.robot.robot import load_robot

MINI_JOINTS = (
    "l_hip_r",
    "l_hip_p",
    "l_knee_p",
    "l_ankle_p",
    "r_hip_r",
    "r_hip_p",
    "r_knee_p",
    "r_ankle_p",
    "l_shoulder",
    "r_shoulder",
)
PURPLE_FOOT_BOX = '<geometry><box size="0.2 0.09 0.03"/></geometry>'


def copy_robot(tmp_path: Path, name: str) -> tuple[Path, Path]:
    """Copies of a built-in robot's config and model in tmp_path: (config, model)."""
    src = ROBOTS_DIR / name
    model = next(p for p in src.iterdir() if p.suffix in (".urdf", ".xml"))
    shutil.copy(src / f"{name}.toml", tmp_path / f"{name}.toml")
    shutil.copy(model, tmp_path / model.name)
    return tmp_path / f"{name}.toml", tmp_path / model.name


def edit(path: Path, old: str, new: str, count: int = -1) -> None:
    text = path.read_text()
    assert old in text, f"{old!r} not in {path.name}"
    path.write_text(text.replace(old, new, count))


def fields(problems: list[Problem]) -> list[str]:
    return [p.field for p in problems]


def only(problems: list[Problem], field: str) -> list[Problem]:
    return [p for p in problems if p.field == field]


def write_box_obj(path: Path, size: tuple[float, float, float]) -> None:
    """A closed box mesh (Wavefront OBJ) of the given size, centred at its origin."""
    hx, hy, hz = (s / 2 for s in size)
    verts = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    faces = [
        (1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2),
        (3, 4, 8), (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4),
    ]  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {x} {y} {z}" for x, y, z in verts] + [f"f {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def purple_with_mesh_feet(tmp_path: Path, mesh_file: str) -> tuple[Path, Path]:
    """Purple whose foot boxes are a mesh ``mesh_file`` (the same box, 0.2 x 0.09 x 0.03)."""
    config, urdf = copy_robot(tmp_path, "purple")
    edit(urdf, PURPLE_FOOT_BOX, f'<geometry><mesh filename="{mesh_file}"/></geometry>')
    return config, urdf


def use_model_table(config: Path, model: str, package_dirs: list[str]) -> None:
    dirs = ", ".join(f'"{d}"' for d in package_dirs)
    text = re.sub(r'^model = .*$', f'[model]\nfile = "{model}"\npackage_dirs = [{dirs}]',
                  config.read_text(), count=1, flags=re.M)  # fmt: skip
    config.write_text(text)


# ----------------------------------------------------------------------- the shipped robots
@pytest.mark.parametrize("name", ["purple", "minibiped", "romeo", "icub"])
def test_builtin_robots_pass(name: str) -> None:
    assert check_robot_config(name) == []


def test_cli_ok(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robot", "check", "minibiped"]) == 0
    assert capsys.readouterr().out == f"minibiped: ok ({len(CHECKS)} checks)\n"


def test_cli_lists_every_problem_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "peak_torque_nm = { default = 40.0, l_shoulder = 10.0, r_shoulder = 10.0 }\n", "")
    edit(config, "[postures.standing]\n", "[postures.standing]\nl_shoulder = 1.5\n")
    assert main(["robot", "check", str(config)]) == 2
    captured = capsys.readouterr()
    lines = captured.out.strip().splitlines()
    assert len(lines) == len(MINI_JOINTS) + 1
    prefix = f"armswing: {config}: "
    assert all(line.startswith(prefix) for line in lines)
    assert sum(line.startswith(prefix + "actuators.peak_torque_nm: ") for line in lines) == 10
    assert sum(line.startswith(prefix + "postures.standing: ") for line in lines) == 1
    assert "Traceback" not in captured.out + captured.err


# ---------------------------------------------------------------------- 1. meshes
def test_missing_mesh_file(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    edit(
        xml,
        "<worldbody>",
        '<asset><mesh name="sole" file="meshes/sole.obj"/></asset>\n  <worldbody>',
    )
    edit(xml, '<geom type="box" size="0.07 0.03 0.01" pos="0.01 0 0.01"/>',
         '<geom type="mesh" mesh="sole" pos="0.01 0 0.01"/>')  # fmt: skip
    problems = check_robot_config(config)
    assert fields(problems) == ["model"]
    message = problems[0].message
    assert "mesh 'sole' file 'meshes/sole.obj' does not exist" in message
    assert f"searched {tmp_path / 'meshes' / 'sole.obj'}" in message


def test_package_mesh_that_does_not_resolve(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    config, _ = purple_with_mesh_feet(tmp_path, "package://feet/meshes/foot.obj")
    use_model_table(config, "purple.urdf", ["pkgs"])
    problems = check_robot_config(config)
    assert fields(problems) == ["model.package_dirs"]
    message = problems[0].message
    assert "file 'package://feet/meshes/foot.obj' does not resolve" in message
    assert str(tmp_path / "pkgs" / "feet" / "meshes" / "foot.obj") in message
    assert str(tmp_path / "ros" / "feet" / "meshes" / "foot.obj") in message
    assert "package folder 'feet'" in message
    # What `armswing jump` would hit: one error naming the mesh, not a MuJoCo traceback.
    with pytest.raises(RobotModelError, match=r"'package://feet/meshes/foot\.obj' does not"):
        build_mujoco_spec(load_robot(config))


def test_package_dirs_resolve_meshes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    config, _ = purple_with_mesh_feet(tmp_path, "package://feet/meshes/foot.obj")
    write_box_obj(tmp_path / "pkgs" / "feet" / "meshes" / "foot.obj", (0.2, 0.09, 0.03))
    use_model_table(config, "purple.urdf", ["pkgs"])
    cfg = load_robot_config(config)
    assert cfg.package_dirs == ((tmp_path / "pkgs").resolve(),)
    assert check_robot_config(config) == []  # the mesh feet pass the sole and corner checks
    model, imap = build_mujoco_model(load_robot(config))
    foot_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == imap.foot_body_ids[0]]
    assert mujoco.mjtGeom.mjGEOM_MESH in [model.geom_type[g] for g in foot_geoms]


def test_ros_package_path_resolves_meshes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    config, _ = purple_with_mesh_feet(tmp_path, "package://feet/meshes/foot.obj")
    write_box_obj(tmp_path / "ws" / "src" / "feet" / "meshes" / "foot.obj", (0.2, 0.09, 0.03))
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"{tmp_path / 'other'}:{tmp_path / 'ws' / 'src'}")
    assert check_robot_config(config) == []
    build_mujoco_model(load_robot(config))


def test_bad_package_dirs_field(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, 'model = "minibiped.xml"', '[model]\nfile = "minibiped.xml"\npackage_dirs = "x"')
    with pytest.raises(ConfigError, match=r"field 'model\.package_dirs' must be a list"):
        load_robot_config(config)
    assert fields(check_robot_config(config)) == ["model.package_dirs"]


def test_model_table_loads_like_model_string(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    use_model_table(config, "minibiped.xml", [])
    cfg = load_robot_config(config)
    assert cfg.model_path == (tmp_path / "minibiped.xml").resolve()
    assert cfg.package_dirs == ()
    assert check_robot_config(config) == []


# ---------------------------------------------------------------------- 2. sole plane
def test_corner_off_the_sole_plane(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "[[0.08, 0.03, 0.0],", "[[0.08, 0.03, 0.01],")
    problems = check_robot_config(config)
    assert fields(problems) == ["contact.corners_in_foot_m"]
    assert problems[0].message.startswith("corner 0 [0.08, 0.03, 0.01] has z = 0.01 m")


def test_foot_geometry_below_the_foot_frame(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    # The sole boxes sink 1 cm below their foot frames (l_foot, r_foot body origins).
    edit(xml, 'size="0.07 0.03 0.01" pos="0.01 0 0.01"', 'size="0.07 0.03 0.01" pos="0.01 0 0"')
    problems = check_robot_config(config)
    assert fields(problems) == ["frames.left_foot", "frames.right_foot"]
    assert "reaches 0.0100 m below foot frame 'l_foot'" in problems[0].message


def test_foot_frame_below_the_foot_geometry(tmp_path: Path) -> None:
    config, urdf = copy_robot(tmp_path, "purple")
    block = re.search(r'<joint name="left_sole_fixed".*?</joint>', urdf.read_text(), re.S)
    assert block is not None
    edit(urdf, block.group(0), block.group(0).replace('xyz="0.02 0 -0.05"', 'xyz="0.02 0 -0.08"'))
    problems = check_robot_config(config)
    assert fields(problems) == ["frames.left_foot"]
    assert "foot frame 'left_sole' lies 0.0300 m below the foot's geometry" in problems[0].message


def test_foot_frame_tilted_against_the_sole(tmp_path: Path) -> None:
    config, urdf = copy_robot(tmp_path, "purple")
    block = re.search(r'<joint name="left_sole_fixed".*?</joint>', urdf.read_text(), re.S)
    assert block is not None
    edit(urdf, block.group(0), block.group(0).replace('rpy="0 0 0"', 'rpy="0 0.1 0"'))
    problems = check_robot_config(config)
    tilted = [p for p in only(problems, "frames.left_foot") if "tilted" in p.message]
    assert len(tilted) == 1
    assert "'left_sole' is tilted 0.1 rad from vertical in every posture" in tilted[0].message
    assert not [f for f in fields(problems) if f.startswith("postures.")]


# ---------------------------------------------------------------------- 3. corners in the foot
def test_corners_outside_the_foot(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(
        config, "[[0.08, 0.03, 0.0], [0.08, -0.03, 0.0],", "[[0.12, 0.03, 0.0], [0.12, -0.03, 0.0],"
    )
    problems = check_robot_config(config)
    assert fields(problems) == ["contact.corners_in_foot_m"] * 2
    assert problems[0].message.startswith("corner 0 [0.12, 0.03, 0.0] lies 0.0400 m outside")
    assert problems[1].message.startswith("corner 1 [0.12, -0.03, 0.0] lies 0.0400 m outside")
    assert "x in [-0.0600, 0.0800]" in problems[0].message


def test_corners_within_the_tolerance_pass(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(
        config,
        "[[0.08, 0.03, 0.0], [0.08, -0.03, 0.0],",
        "[[0.085, 0.03, 0.0], [0.085, -0.03, 0.0],",
    )
    assert check_robot_config(config) == []


# ---------------------------------------------------------------------- 4. flywheel
def test_mirrored_swing_axes_cancel(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    edit(xml, '<joint name="r_shoulder" axis="0 1 0" range="-3.0 1.0"/>',
         '<joint name="r_shoulder" axis="0 -1 0" range="-1.0 3.0"/>')  # fmt: skip
    problems = check_robot_config(config)
    assert fields(problems) == ["arms.swing_joints"]
    message = problems[0].message
    assert "turning ['l_shoulder', 'r_shoulder'] together" in message
    assert "(0% of their 0.0107 kg m^2 alone: l_shoulder -0.0054, r_shoulder +0.0054)" in message
    assert "axes point opposite ways (l_shoulder (+0, +1, +0), r_shoulder (+0, -1, +0)" in message
    assert "check the joint axes" in message


def test_opposite_momenta_of_an_asymmetric_posture_pass(tmp_path: Path) -> None:
    """One arm raised forward gives the opposite pitch momentum per rate of the hanging one
    (+0.0094 vs -0.0050 kg m^2) with the same axes: physics, not a mirrored joint."""
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "[postures.standing]\n", "[postures.standing]\nl_shoulder = -1.5\n")
    assert check_robot_config(config) == []


def test_swing_joints_without_pitch_momentum(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    for side in "lr":
        edit(
            xml,
            f'<joint name="{side}_shoulder" axis="0 1 0"',
            f'<joint name="{side}_shoulder" axis="0 0 1"',
        )
    problems = check_robot_config(config)
    assert fields(problems) == ["arms.swing_joints"]
    assert "give no pitch angular momentum" in problems[0].message


# ---------------------------------------------------------------------- 5. actuator limits
def test_missing_actuator_limits_all_listed(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "peak_torque_nm = { default = 40.0, l_shoulder = 10.0, r_shoulder = 10.0 }\n", "")
    edit(config, "max_speed_rad_s = 25.0", "max_speed_rad_s = 0.0")
    problems = check_robot_config(config)
    torque = only(problems, "actuators.peak_torque_nm")
    speed = only(problems, "actuators.max_speed_rad_s")
    assert len(problems) == len(torque) + len(speed)
    for found, what in ((torque, "peak torque"), (speed, "no-load speed")):
        named = [re.match(r"joint '(\w+)' has no ", p.message) for p in found]
        assert [m.group(1) for m in named if m] == list(MINI_JOINTS), what
    assert "[actuators] peak_torque_nm gives nothing" in torque[0].message
    assert "[actuators] max_speed_rad_s gives 0" in speed[0].message


def test_zero_torque_of_one_joint(tmp_path: Path) -> None:
    config, urdf = copy_robot(tmp_path, "purple")
    edit(urdf, 'effort="30" velocity="30"/>\n  </joint>\n  <link name="left_sole"/>',
         'effort="0" velocity="30"/>\n  </joint>\n  <link name="left_sole"/>')  # fmt: skip
    problems = check_robot_config(config)
    assert fields(problems) == ["actuators.peak_torque_nm"]
    assert problems[0].message.startswith("joint 'left_ankle_roll' has no peak torque")


# ---------------------------------------------------------------------- 6. postures
def test_posture_outside_joint_limits(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "[postures.standing]\n", "[postures.standing]\nl_shoulder = 1.5\n")
    problems = check_robot_config(config)
    assert fields(problems) == ["postures.standing"]
    assert problems[0].message == "joint 'l_shoulder' = 1.5 rad is outside its limits [-3, 1] rad"


def test_unnamed_joint_at_zero_outside_limits(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    edit(xml, '<joint name="r_shoulder" axis="0 1 0" range="-3.0 1.0"/>',
         '<joint name="r_shoulder" axis="0 1 0" range="-3.0 -0.5"/>')  # fmt: skip
    problems = check_robot_config(config)
    assert fields(problems) == ["postures.crouch", "postures.extended", "postures.standing"]
    assert "joint 'r_shoulder' = 0 rad (not named, so 0) is outside" in problems[0].message


def test_tilted_posture(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "l_knee_p = 1.6\nl_ankle_p = -0.8", "l_knee_p = 1.6\nl_ankle_p = -0.7")
    problems = check_robot_config(config)
    assert fields(problems) == ["postures.crouch"]
    assert problems[0].message.startswith("tilts sole 'l_foot' by 0.1 rad")


def test_unknown_joint_in_posture(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, "[postures.extended]\n", "[postures.extended]\nl_wrist = 0.1\n")
    problems = check_robot_config(config)
    assert fields(problems) == ["postures.extended"]
    assert problems[0].message.startswith("names unknown joint(s) ['l_wrist']")


# ---------------------------------------------------------------------- configs that do not load
def test_missing_model_file_is_one_problem(tmp_path: Path) -> None:
    config, xml = copy_robot(tmp_path, "minibiped")
    xml.unlink()
    problems = check_robot_config(config)
    assert fields(problems) == ["model"]
    assert "minibiped.xml' does not exist" in problems[0].message


def test_unknown_frame_is_one_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(config, 'left_foot = "l_foot"', 'left_foot = "l_toe"')
    problems = check_robot_config(config)
    assert fields(problems) == ["frames.left_foot"]
    assert problems[0].message.startswith("'l_toe' is not a frame of 'minibiped.xml'")
    assert main(["robot", "check", str(config)]) == 2
    out = capsys.readouterr().out
    assert out.startswith(f"armswing: {config}: frames.left_foot: 'l_toe' is not a frame")
    assert len(out.strip().splitlines()) == 1


def test_unknown_arm_joint_is_one_problem(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(
        config,
        'joints = ["l_shoulder", "r_shoulder"]',
        'joints = ["l_shoulder", "r_shoulder", "neck"]',
    )
    problems = check_robot_config(config)
    assert fields(problems) == ["arms.joints"]
    assert "names unknown joint(s) ['neck']" in problems[0].message


def purple_with_faults(tmp_path: Path, torso: str = "torsoo") -> Path:
    """A copy of Purple's config with independent faults: a negative friction, a knee
    limit fraction above 1, the torso frame ``torso``, a misspelt joint in the crouch."""
    config, _ = copy_robot(tmp_path, "purple")
    edit(config, "friction = 0.8", "friction = -0.8")
    edit(config, "torque_speed_knee = 0.5", "torque_speed_knee = 2")
    edit(config, 'torso = "torso"', f'torso = "{torso}"')
    edit(
        config,
        "[postures.crouch]\nleft_hip_pitch = -0.8\nleft_knee",
        "[postures.crouch]\nleft_hip_pitch = -0.8\nleft_kne",
    )
    return config


PURPLE_JOINTS = [
    "left_hip_yaw", "left_hip_roll", "left_hip_pitch", "left_knee", "left_ankle_pitch",
    "left_ankle_roll", "left_shoulder_pitch", "left_elbow_pitch", "right_hip_yaw",
    "right_hip_roll", "right_hip_pitch", "right_knee", "right_ankle_pitch", "right_ankle_roll",
    "right_shoulder_pitch", "right_elbow_pitch",
]  # fmt: skip


def test_every_fault_of_a_config_is_one_line_in_one_pass(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = purple_with_faults(tmp_path)
    assert main(["robot", "check", str(config)]) == 2
    lines = capsys.readouterr().out.splitlines()
    prefix = f"armswing: {config}: "
    assert [line.removeprefix(prefix).split(":")[0] for line in lines] == [
        "contact.friction",
        "actuators.torque_speed_knee",
        "frames.torso",
        "postures.crouch",
    ]
    assert lines[0] == prefix + "contact.friction: -0.8 is outside [0.0, 5.0]"
    assert lines[1] == prefix + "actuators.torque_speed_knee: 2.0 is outside [0.0, 1.0]"
    assert lines[2].startswith(prefix + "frames.torso: 'torsoo' is not a frame of 'purple.urdf'")
    assert lines[3] == (
        prefix + "postures.crouch: names unknown joint(s) ['left_kne']; the model "
        f"'purple.urdf' has {PURPLE_JOINTS}"
    )


def test_the_model_checks_still_run_beside_the_bad_fields(tmp_path: Path) -> None:
    config = purple_with_faults(tmp_path, torso="torso")
    edit(config, "[0.10, 0.045, 0.0]", "[0.10, 0.045, 0.02]")  # a corner off the sole plane
    problems = check_robot_config(config)
    assert fields(problems) == [
        "contact.friction",
        "actuators.torque_speed_knee",
        "postures.crouch",
        "contact.corners_in_foot_m",
    ]
    assert problems[3].message.startswith("corner 0 [0.1, 0.045, 0.02] has z = 0.02 m")


def test_a_jump_names_the_first_bad_field_and_how_many_more(tmp_path: Path) -> None:
    config = purple_with_faults(tmp_path, torso="torso")
    with pytest.raises(ConfigError) as error:
        load_robot_config(config)
    assert str(error.value) == (
        f"{config}: field 'contact.friction' = -0.8 is outside [0.0, 5.0] (and 1 more bad "
        f"field: 'armswing robot check {config}' lists them all)"
    )


@pytest.mark.parametrize("text", ["name = [unclosed\n", None])
def test_unreadable_config_is_one_problem(tmp_path: Path, text: str | None) -> None:
    config = tmp_path / "robot.toml"
    if text is not None:
        config.write_text(text)
    problems = check_robot_config(config)
    assert fields(problems) == ["config"]


# ------------------------------------------------------------------------- 8. frame axes
def test_a_tiny_tilt_prints_its_size(tmp_path: Path) -> None:
    """A sole tilted 3e-6 rad (rpy written 1.5708 for pi/2) prints 3e-06, not 0.0000."""
    config, urdf = copy_robot(tmp_path, "purple")
    block = re.search(r'<joint name="left_sole_fixed".*?</joint>', urdf.read_text(), re.S)
    assert block is not None
    edit(urdf, block.group(0), block.group(0).replace('rpy="0 0 0"', 'rpy="0 3e-6 0"'))
    tilted = [p for p in check_robot_config(config) if "tilted" in p.message]
    assert "is tilted 3e-06 rad" in tilted[0].message


def test_swapped_feet_are_a_model_facing_backwards(tmp_path: Path) -> None:
    config, _ = copy_robot(tmp_path, "minibiped")
    edit(
        config,
        'left_foot = "l_foot"\nright_foot = "r_foot"',
        'left_foot = "r_foot"\nright_foot = "l_foot"',
    )
    problems = only(check_robot_config(config), "frames.left_foot")
    assert len(problems) == 1
    assert "lies 0." in problems[0].message and "to the right (-y)" in problems[0].message
    assert "turn its root half a turn about z" in problems[0].message


def test_a_foot_frame_facing_backwards(tmp_path: Path) -> None:
    config, urdf = copy_robot(tmp_path, "purple")
    block = re.search(r'<joint name="right_sole_fixed".*?</joint>', urdf.read_text(), re.S)
    assert block is not None
    edit(urdf, block.group(0), block.group(0).replace('rpy="0 0 0"', 'rpy="0 0 3.141592653589793"'))
    problems = [p for p in check_robot_config(config) if "x axis" in p.message]
    assert fields(problems) == ["frames.right_foot"]
    assert "has its x axis along [-1.0, " in problems[0].message


def test_a_torso_frame_without_the_world_axes(tmp_path: Path) -> None:
    """iCub's own chest frame has y up: the torso-level tasks would turn the trunk."""
    config, _ = copy_robot(tmp_path, "icub")
    edit(config, 'torso = "chest_level"', 'torso = "chest"')
    problems = check_robot_config(config)
    assert fields(problems) == ["frames.torso"]
    assert problems[0].message.startswith("torso frame 'chest' is turned 1.57 rad from the")
