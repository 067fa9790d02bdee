"""Generate ``purple.urdf``, the single model description of the biped Purple.

Purple is the paper's 22-DoF biped with arms (floating base + 16 joints). The
paper gives no dimensions, so every number below is chosen and justified in
``docs/robot.md``: segment lengths and masses follow the human anthropometric
tables of Winter (2009), *Biomechanics and Motor Control of Human Movement*,
4th ed., Table 4.1, scaled to a 1.3 m, 39.4 kg robot; actuator limits follow
published quasi-direct-drive humanoid actuators.

The URDF is the source of truth: Pinocchio reads it directly and MuJoCo reads it
through ``mujoco.MjSpec`` (see ``armswing.robot.mujoco_model``). This script is
the only place that writes it; ``tests/robot/test_purple_files.py`` checks that
the committed file is exactly what this script produces.

Run: ``python -m armswing.robots.purple.generate``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Segment:
    """A rigid link: mass [kg], COM offset in the link frame [m], box size for inertia [m]."""

    mass_kg: float
    com_in_link_m: tuple[float, float, float]
    box_size_m: tuple[float, float, float]


def box_inertia(mass_kg: float, size_m: tuple[float, float, float]) -> tuple[float, float, float]:
    """Principal inertia [kg m^2] of a solid box of side lengths ``size_m`` about its centre."""
    a, b, c = size_m
    return (
        mass_kg * (b * b + c * c) / 12.0,
        mass_kg * (a * a + c * c) / 12.0,
        mass_kg * (a * a + b * b) / 12.0,
    )


# Segments (see docs/robot.md for the derivation of each number).
TORSO = Segment(22.0, (0.0, 0.0, 0.20), (0.20, 0.30, 0.50))
HIP_YAW = Segment(0.5, (0.0, 0.0, -0.02), (0.08, 0.06, 0.06))
HIP_ROLL = Segment(0.6, (0.0, 0.0, 0.0), (0.08, 0.08, 0.08))
THIGH = Segment(3.2, (0.0, 0.0, -0.13), (0.09, 0.09, 0.30))
SHANK = Segment(1.8, (0.0, 0.0, -0.12), (0.07, 0.07, 0.30))
ANKLE = Segment(0.1, (0.0, 0.0, 0.0), (0.04, 0.04, 0.04))
FOOT = Segment(0.6, (0.02, 0.0, -0.035), (0.20, 0.09, 0.03))
UPPER_ARM = Segment(1.06, (0.0, 0.0, -0.10), (0.06, 0.06, 0.24))
FOREARM = Segment(0.84, (0.0, 0.0, -0.13), (0.05, 0.05, 0.26))

HIP_Y_M = 0.09  # lateral offset of each hip from the pelvis centre
HIP_YAW_Z_M = -0.05  # hip-yaw axis below the pelvis origin
HIP_ROLL_Z_M = -0.04  # hip-roll/pitch axes below the hip-yaw axis
THIGH_LENGTH_M = 0.30
SHANK_LENGTH_M = 0.30
ANKLE_TO_SOLE_Z_M = -0.05
SOLE_X_M = 0.02  # sole centre ahead of the ankle axis
SHOULDER_Y_M = 0.17
SHOULDER_Z_M = 0.40
UPPER_ARM_LENGTH_M = 0.24

# name suffix: (axis, lower [rad], upper [rad], peak torque [N m], no-load speed [rad/s])
LEG_JOINTS = {
    "hip_yaw": ((0, 0, 1), -0.6, 0.6, 40.0, 30.0),
    "hip_roll": ((1, 0, 0), -0.5, 0.5, 80.0, 30.0),
    "hip_pitch": ((0, 1, 0), -2.2, 0.6, 120.0, 40.0),
    "knee": ((0, 1, 0), 0.0, 2.4, 150.0, 40.0),
    "ankle_pitch": ((0, 1, 0), -1.0, 0.8, 60.0, 40.0),
    "ankle_roll": ((1, 0, 0), -0.4, 0.4, 30.0, 30.0),
}
ARM_JOINTS = {
    "shoulder_pitch": ((0, 1, 0), -3.1, 1.0, 30.0, 30.0),
    "elbow_pitch": ((0, 1, 0), -2.5, 0.0, 20.0, 30.0),
}


def _f(x: float) -> str:
    return f"{x:.6g}"


def _vec(v: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


def _link(name: str, seg: Segment | None, rgba: str = "0.5 0.3 0.7 1") -> str:
    if seg is None:
        return f'  <link name="{name}"/>\n'
    ixx, iyy, izz = box_inertia(seg.mass_kg, seg.box_size_m)
    return (
        f'  <link name="{name}">\n'
        f"    <inertial>\n"
        f'      <origin xyz="{_vec(seg.com_in_link_m)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(seg.mass_kg)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>\n'
        f"    </inertial>\n"
        f"    <visual>\n"
        f'      <origin xyz="{_vec(seg.com_in_link_m)}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{_vec(seg.box_size_m)}"/></geometry>\n'
        f'      <material name="{name}_material"><color rgba="{rgba}"/></material>\n'
        f"    </visual>\n"
        f"    <collision>\n"
        f'      <origin xyz="{_vec(seg.com_in_link_m)}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{_vec(seg.box_size_m)}"/></geometry>\n'
        f"    </collision>\n"
        f"  </link>\n"
    )


def _joint(
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    spec: tuple[tuple[int, int, int], float, float, float, float] | None,
) -> str:
    if spec is None:
        return (
            f'  <joint name="{name}" type="fixed">\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/>\n'
            f"  </joint>\n"
        )
    axis, lower, upper, effort, velocity = spec
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/>\n'
        f'    <axis xyz="{_vec(tuple(float(a) for a in axis))}"/>\n'
        f'    <limit lower="{_f(lower)}" upper="{_f(upper)}" effort="{_f(effort)}" '
        f'velocity="{_f(velocity)}"/>\n'
        f"  </joint>\n"
    )


def urdf_text() -> str:
    """The complete URDF of Purple as a string (deterministic)."""
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Generated by armswing/robots/purple/generate.py: edit that script, not this file. -->\n",
        '<robot name="purple">\n',
        _link("torso", TORSO, "0.45 0.25 0.65 1"),
    ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        p = f"{side}_"
        j = LEG_JOINTS
        parts += [
            _link(p + "hip_yaw_link", HIP_YAW),
            _joint(
                p + "hip_yaw",
                "torso",
                p + "hip_yaw_link",
                (0, sign * HIP_Y_M, HIP_YAW_Z_M),
                j["hip_yaw"],
            ),
            _link(p + "hip_roll_link", HIP_ROLL),
            _joint(
                p + "hip_roll",
                p + "hip_yaw_link",
                p + "hip_roll_link",
                (0, 0, HIP_ROLL_Z_M),
                j["hip_roll"],
            ),
            _link(p + "thigh", THIGH),
            _joint(p + "hip_pitch", p + "hip_roll_link", p + "thigh", (0, 0, 0), j["hip_pitch"]),
            _link(p + "shank", SHANK),
            _joint(p + "knee", p + "thigh", p + "shank", (0, 0, -THIGH_LENGTH_M), j["knee"]),
            _link(p + "ankle_link", ANKLE),
            _joint(
                p + "ankle_pitch",
                p + "shank",
                p + "ankle_link",
                (0, 0, -SHANK_LENGTH_M),
                j["ankle_pitch"],
            ),
            _link(p + "foot", FOOT, "0.3 0.3 0.3 1"),
            _joint(p + "ankle_roll", p + "ankle_link", p + "foot", (0, 0, 0), j["ankle_roll"]),
            _link(p + "sole", None),
            _joint(
                p + "sole_fixed", p + "foot", p + "sole", (SOLE_X_M, 0, ANKLE_TO_SOLE_Z_M), None
            ),
        ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        p = f"{side}_"
        j = ARM_JOINTS
        parts += [
            _link(p + "upper_arm", UPPER_ARM, "0.6 0.4 0.8 1"),
            _joint(
                p + "shoulder_pitch",
                "torso",
                p + "upper_arm",
                (0, sign * SHOULDER_Y_M, SHOULDER_Z_M),
                j["shoulder_pitch"],
            ),
            _link(p + "forearm", FOREARM, "0.6 0.4 0.8 1"),
            _joint(
                p + "elbow_pitch",
                p + "upper_arm",
                p + "forearm",
                (0, 0, -UPPER_ARM_LENGTH_M),
                j["elbow_pitch"],
            ),
        ]
    parts.append("</robot>\n")
    return "".join(parts)


def main() -> None:
    (HERE / "purple.urdf").write_text(urdf_text())


if __name__ == "__main__":
    main()
