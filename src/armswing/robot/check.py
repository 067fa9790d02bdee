"""``armswing robot check``: every problem a jump would hit with a robot config, before it runs.

:func:`check_robot_config` loads a robot config and its model and returns a list of
:class:`Problem` (the config field to fix and what would be right); an empty list means
the robot is fit to jump. It never raises for a bad config, and finds every problem in
one pass: each bad field of the config (the loader reports them all,
:func:`armswing.robot.config.read_robot_config`) and each frame or joint name the model
lacks is one problem, and the checks run that those leave possible (none but the mesh
files where the model does not load or a frame is unknown; a check whose fields were bad
is skipped). A config that is no TOML file is one problem.

The checks (:data:`CHECKS`), each a small function of the loaded robot:

1. ``meshes``: every mesh file of the model exists. ``package://NAME/...`` resolves
   through ``[model] package_dirs``, then ``ROS_PACKAGE_PATH``
   (:mod:`armswing.robot.packages`); a plain path relative to the model file's directory
   (and the MJCF ``meshdir``). MuJoCo would fail on any other at ``armswing jump``.
2. ``mujoco``: MuJoCo compiles the simulated model (model file plus armswing's contact
   spheres and motors) -- skipped when a mesh is missing, which (1) reports.
3. ``sole plane``: the sole corners (``contact.corners_in_foot_m``) have z = 0 in the foot
   frame, i.e. the foot frame lies in the sole plane; and where the foot body has geoms,
   the foot frame is the lowest point of that geometry (its lowest point at z = 0 in the
   foot frame within :data:`SOLE_HEIGHT_TOL_M`; with flat soles this is the lowest point in
   the standing posture). A foot frame whose z axis is tilted by the same rotation in every
   posture is a frame rotated against its sole (``frames.*_foot``); see (7) for a posture
   that tilts it.
4. ``corners in foot``: where the foot body has geoms, every sole corner lies within their
   footprint (the bounding box in the foot frame's x-y plane, within
   :data:`FOOTPRINT_TOL_M`), else the robot would stand on points beside its feet.
5. ``flywheel``: the swing joints' axes point the same way in the standing posture, and
   turning them together (the F-SLIP flywheel,
   :func:`armswing.fslip.params.swing_pitch_momentum_per_rate_kg_m2`) gives a centroidal
   pitch momentum of at least :data:`FLYWHEEL_CANCEL_FRACTION` of the sum of the joints'
   absolute contributions. Mirrored axes (one arm +y, the other -y) cancel: the flywheel
   inertia is near zero and the arms swing apart. (A single joint's contribution may
   change sign with the posture, so opposite contributions alone are not a problem.)
6. ``actuator limits``: every joint has a peak torque and a no-load speed (> 0, finite)
   from the model file or ``[actuators]`` (``peak_torque_nm``, ``max_speed_rad_s``).
7. ``postures``: every posture names only joints of the model, keeps every joint (named
   or, at 0, unnamed) within its limits and keeps both soles flat.
8. ``frame axes``: in the standing posture (base at the world's axes) the robot faces +x
   with its left foot at +y (armswing's world: x forward, y left, z up), each foot frame's
   x axis points forward, and the torso frame has the world's axes within
   :data:`TORSO_AXES_TOL_RAD` (the torso-level tasks hold it there; a frame with y up, or
   a model whose root faces backwards, passes every other check).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

from armswing.errors import ArmswingError, ConfigError, RobotModelError
from armswing.robot.check_model import (
    CORNER_Z_TOL_M,
    FLYWHEEL_CANCEL_FRACTION,
    FOOT_FIELDS,
    FOOTPRINT_TOL_M,
    SAME_TILT_TOL,
    SOLE_HEIGHT_TOL_M,
    TORSO_AXES_TOL_RAD,
    CheckedRobot,
    FootGeometry,
    Problem,
    mesh_files_of,
    tilt_rad,
)
from armswing.robot.config import read_robot_config, resolve_robot
from armswing.robot.info import ANGULAR_PITCH_ROW, BASE_NV, JOINTS_Q, JOINTS_V
from armswing.robot.packages import MeshFile, describe_unresolved
from armswing.robot.robot import (
    FLAT_FOOT_TOL_RAD,
    Robot,
    _load_pinocchio_model,
    actuator_limit_values,
    is_actuator_limit,
    name_problems,
)


# ---------------------------------------------------------------------------- the checks
def check_meshes(r: CheckedRobot) -> list[Problem]:
    """(1) Every mesh file of the model exists (``package://`` through the package dirs)."""
    return _mesh_problems(r.meshes)


def _mesh_problems(meshes: list[MeshFile]) -> list[Problem]:
    out = []
    for mesh in meshes:
        if mesh.resolved is None:
            where = "model.package_dirs" if mesh.is_package else "model"
            out.append(Problem(where, describe_unresolved(mesh)))
    return out


def check_mujoco_compiles(r: CheckedRobot) -> list[Problem]:
    """(2) MuJoCo compiles the simulated model (skipped while a mesh is missing)."""
    _, _, error = r.simulated
    if error:
        return [Problem("model", f"MuJoCo cannot build the simulated model from it: {error}")]
    return []


def check_sole_plane(r: CheckedRobot) -> list[Problem]:
    """(3) Corners at z = 0; the foot frame at the sole (lowest point of the foot's geometry)
    with its z axis along the sole normal."""
    cfg = r.config
    out = []
    for i, corner in enumerate(cfg.corners_in_foot_m):
        if abs(corner[2]) > CORNER_Z_TOL_M:
            out.append(
                Problem(
                    "contact.corners_in_foot_m",
                    f"corner {i} {corner.tolist()} has z = {corner[2]:g} m: the corners must lie "
                    "in the sole plane z = 0 of the foot frame (the foot frame's origin on the "
                    "sole); set z = 0, or move the foot frame onto the sole in the model",
                )
            )
    names = sorted(cfg.postures)
    axes = {name: r.sole_z_axes(name) for name in names}
    for foot in range(2):
        standing = axes["standing"][foot]
        tilt = tilt_rad(standing)
        same = all(np.linalg.norm(axes[n][foot] - standing) < SAME_TILT_TOL for n in names)
        if tilt > FLAT_FOOT_TOL_RAD and same:
            out.append(
                Problem(
                    FOOT_FIELDS[foot],
                    f"the z axis of foot frame '{cfg.foot_frames[foot]}' is tilted {tilt:.4g} rad "
                    "from vertical in every posture: the foot frame is rotated against the sole; "
                    "its z axis must be the sole's normal (fix the frame's rotation in the model)",
                )
            )
    _, geometry, _ = r.simulated
    for foot, geom in enumerate(geometry):
        if geom is None:
            continue
        z_low = float(geom.lower[2])
        frame = cfg.foot_frames[foot]
        if z_low < -SOLE_HEIGHT_TOL_M:
            out.append(
                Problem(
                    FOOT_FIELDS[foot],
                    f"the foot's geometry reaches {-z_low:.4f} m below foot frame '{frame}': the "
                    "frame must be on the sole, the lowest point of the foot in the standing "
                    f"posture (move its origin {-z_low:.4f} m down along its z axis)",
                )
            )
        elif z_low > SOLE_HEIGHT_TOL_M:
            out.append(
                Problem(
                    FOOT_FIELDS[foot],
                    f"foot frame '{frame}' lies {z_low:.4f} m below the foot's geometry (its "
                    f"lowest point is at z = {z_low:.4f} m in the foot frame): the robot would "
                    f"stand on corners below its sole; move the frame's origin {z_low:.4f} m up "
                    "onto the sole",
                )
            )
    return out


def check_corners_in_foot(r: CheckedRobot) -> list[Problem]:
    """(4) Every corner lies within the foot geometry's footprint (x-y box in the foot frame)."""
    cfg = r.config
    _, geometry, _ = r.simulated
    out = []
    for i, corner in enumerate(cfg.corners_in_foot_m):
        worst = None
        for foot, geom in enumerate(geometry):
            if geom is None:
                continue
            below = geom.lower[:2] - corner[:2]
            above = corner[:2] - geom.upper[:2]
            outside = float(np.max(np.maximum(np.maximum(below, above), 0.0)))
            if outside > FOOTPRINT_TOL_M and (worst is None or outside > worst[0]):
                worst = (outside, foot, geom)
        if worst is not None:
            outside, foot, geom = worst
            out.append(
                Problem(
                    "contact.corners_in_foot_m",
                    f"corner {i} {corner.tolist()} lies {outside:.4f} m outside the geometry of "
                    f"foot '{cfg.foot_frames[foot]}' (x in [{geom.lower[0]:.4f}, "
                    f"{geom.upper[0]:.4f}], y in [{geom.lower[1]:.4f}, {geom.upper[1]:.4f}] m in "
                    "the foot frame); the corners should be on the sole's outline",
                )
            )
    return out


def check_flywheel(r: CheckedRobot) -> list[Problem]:
    """(5) The swing joints add up to a flywheel: their axes point the same way and their
    pitch momenta, moving together in the standing posture, do not cancel."""
    if r.reported("arms"):
        return []  # the swing joints are a stand-in
    robot = r.robot
    model = robot.model
    q = r.posture_q("standing")
    data = model.createData()
    A = pin.computeCentroidalMap(model, data, q)
    pin.computeJointJacobians(model, data, q)
    idx = np.flatnonzero(robot.swing_mask)
    names = [robot.joint_names[i] for i in idx]
    parts = np.array(A[ANGULAR_PITCH_ROW, BASE_NV + idx])
    axes = [
        np.array(
            pin.getJointJacobian(model, data, model.getJointId(n), pin.WORLD)[3:6, BASE_NV + i]
        )
        for n, i in zip(names, idx, strict=True)
    ]
    combined = float(parts.sum())
    total = float(np.abs(parts).sum())
    if total < 1e-9:
        return [
            Problem(
                "arms.swing_joints",
                f"the swing joints {names} give no pitch angular momentum when they turn: the "
                "F-SLIP flywheel inertia is 0 kg m^2; swing joints must turn about the pitch "
                "(y) axis",
            )
        ]
    reference = axes[int(np.argmax(np.abs(parts)))]
    mirrored = [n for n, a in zip(names, axes, strict=True) if float(a @ reference) < -1e-6]
    cancel = abs(combined) < FLYWHEEL_CANCEL_FRACTION * total
    if not mirrored and not cancel:
        return []
    alone = ", ".join(f"{n} {p:+.4f}" for n, p in zip(names, parts, strict=True))
    axis_text = ", ".join(
        f"{n} ({a[0]:+.2g}, {a[1]:+.2g}, {a[2]:+.2g})" for n, a in zip(names, axes, strict=True)
    )
    why = (
        f"their axes point opposite ways ({axis_text} in the standing posture), so at one rate "
        "the arms swing apart"
        if mirrored
        else "their momenta cancel"
    )
    return [
        Problem(
            "arms.swing_joints",
            f"turning {names} together at 1 rad/s in the standing posture gives a pitch "
            f"momentum of {combined:+.4f} kg m^2 ({abs(combined) / total:.0%} of their "
            f"{total:.4f} kg m^2 alone: {alone}): {why}; check the joint axes in the model "
            "(mirrored joints, one axis +y and the other -y?): the swing joints must turn the "
            "same way",
        )
    ]


def check_actuator_limits(r: CheckedRobot) -> list[Problem]:
    """(6) Every joint has a peak torque and a no-load speed > 0 and finite."""
    cfg = r.config
    names = r.robot.joint_names
    out = []
    for key, what, from_model, override, tag in (
        ("peak_torque_nm", "peak torque", r.model_torque_nm, cfg.torque_limit_nm, "effort"),
        (
            "max_speed_rad_s",
            "no-load speed",
            r.model_speed_rad_s,
            cfg.speed_limit_rad_s,
            "velocity",
        ),
    ):
        if r.reported(f"actuators.{key}"):
            continue  # its values are stand-ins
        values = actuator_limit_values(names, from_model, override)
        for i, name in enumerate(names):
            if is_actuator_limit(values[i]):
                continue
            given = override.get(name, override.get("default"))
            config_text = "nothing" if given is None else f"{given:g}"
            out.append(
                Problem(
                    f"actuators.{key}",
                    f"joint '{name}' has no {what}: the model file gives {from_model[i]:g} and "
                    f"[actuators] {key} gives {config_text}; give a value > 0 in the model file "
                    f"(URDF <limit {tag}=...>) or in [actuators] {key} (per joint or 'default')",
                )
            )
    return out


def check_postures(r: CheckedRobot) -> list[Problem]:
    """(7) Postures keep every joint within its limits and the soles flat (their unknown
    joints are the loader's problems, :func:`armswing.robot.robot.name_problems`)."""
    cfg = r.config
    robot = r.robot
    out = []
    names = sorted(cfg.postures)
    axes = {name: r.sole_z_axes(name) for name in names}
    # A posture with a bad angle or an unknown joint (a problem already) is not judged:
    # the joint it meant is at 0 here.
    judged = [
        n
        for n in names
        if not r.reported(f"postures.{n}") and all(j in robot.joint_names for j in cfg.postures[n])
    ]
    for name in judged:
        posture = cfg.postures[name]
        field_name = f"postures.{name}"
        values = r.posture_q(name)[JOINTS_Q]
        for i, joint in enumerate(robot.joint_names):
            lo, hi = robot.position_lower_rad[i], robot.position_upper_rad[i]
            if lo - 1e-9 <= values[i] <= hi + 1e-9:
                continue
            unnamed = "" if joint in posture else " (not named, so 0)"
            out.append(
                Problem(
                    field_name,
                    f"joint '{joint}' = {values[i]:g} rad{unnamed} is outside its limits "
                    f"[{lo:g}, {hi:g}] rad",
                )
            )
    for foot in range(2):
        standing = axes["standing"][foot]
        if all(np.linalg.norm(axes[n][foot] - standing) < SAME_TILT_TOL for n in names):
            continue  # the same tilt everywhere: the frame's, reported by check_sole_plane
        for name in judged:
            tilt = tilt_rad(axes[name][foot])
            if tilt > FLAT_FOOT_TOL_RAD:
                out.append(
                    Problem(
                        f"postures.{name}",
                        f"tilts sole '{cfg.foot_frames[foot]}' by {tilt:.4g} rad; postures must "
                        "keep both soles flat (in a pitch chain the ankle pitch undoes the hip "
                        "pitch and the knee: ankle = -(hip + knee) when their axes point the "
                        "same way)",
                    )
                )
    return out


def check_frame_axes(r: CheckedRobot) -> list[Problem]:
    """(8) The robot faces +x with its left foot at +y; the feet's x axes forward; the torso
    frame at the world's axes; all in the standing posture."""
    cfg, robot = r.config, r.robot
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, r.posture_q("standing"))
    left, right = (data.oMf[f] for f in robot.foot_frame_ids)
    out = []
    gap_m = float(left.translation[1] - right.translation[1])
    if gap_m <= 0.0:
        out.append(
            Problem(
                FOOT_FIELDS[0],
                f"left foot frame '{cfg.foot_frames[0]}' lies {-gap_m:.3f} m to the right "
                f"(-y) of right foot frame '{cfg.foot_frames[1]}' in the standing posture: "
                "armswing stands the model with x forward and y to its left, so the model "
                "faces -x (turn its root half a turn about z) or the feet are swapped",
            )
        )
    for foot, placement in enumerate((left, right)):
        forward = placement.rotation[:, 0]
        if forward[0] <= 0.0:
            out.append(
                Problem(
                    FOOT_FIELDS[foot],
                    f"foot frame '{cfg.foot_frames[foot]}' has its x axis along "
                    f"{np.round(forward, 3).tolist()} in the standing posture: it must point "
                    "forward (+x), the sole corners' x; turn the frame about its z axis",
                )
            )
    torso = data.oMf[robot.torso_frame_id].rotation
    angle = float(np.linalg.norm(pin.log3(torso)))
    if angle > TORSO_AXES_TOL_RAD:
        out.append(
            Problem(
                "frames.torso",
                f"torso frame '{cfg.torso_frame}' is turned {angle:.2f} rad from the world's "
                f"axes in the standing posture (its z axis along "
                f"{np.round(torso[:, 2], 3).tolist()}): the torso-level tasks hold it at x "
                "forward, z up; name a frame with those axes (add a fixed frame on the torso "
                "link, docs/adding-a-robot.md step 5)",
            )
        )
    return out


CHECKS: tuple[tuple[str, Callable[[CheckedRobot], list[Problem]]], ...] = (
    ("meshes", check_meshes),
    ("mujoco", check_mujoco_compiles),
    ("sole plane", check_sole_plane),
    ("corners in foot", check_corners_in_foot),
    ("flywheel", check_flywheel),
    ("actuator limits", check_actuator_limits),
    ("postures", check_postures),
    ("frame axes", check_frame_axes),
)


# ------------------------------------------------------------------------------ loading
def _problem_of_error(error: ArmswingError) -> Problem:
    """One :class:`Problem` from a load error's message ``PATH: field 'X' ...``."""
    text = str(error)
    match = re.search(r"field '([^']+)'\s*", text)
    if match is not None:
        rest = text[match.end() :]
        return Problem(match.group(1), rest[2:] if rest.startswith("= ") else rest)
    if isinstance(error, ConfigError):
        return Problem("config", text)
    return Problem("frames" if "foot frames" in text else "model", text)


def _load(path: Path) -> tuple[CheckedRobot | None, list[Problem]]:
    """The config and a Robot of it that the checks can look at, and the problems found on
    the way: every bad field of the config, every name the model lacks. The Robot is built
    without its postures, with stand-in actuator limits (the checks look at both
    themselves) and without the unknown joints; None where the model does not load or a
    frame is bad, and then only the mesh files are checked."""
    config, errors = read_robot_config(path)
    problems = [_problem_of_error(e) for e in errors]
    if any(p.field in ("model", "model.file") for p in problems):
        return None, problems
    try:
        model = _load_pinocchio_model(config.model_path)
    except RobotModelError as e:
        return None, [*problems, _problem_of_error(e)]
    problems += [_problem_of_error(e) for e in name_problems(config, model)]
    bad = frozenset(p.field for p in problems)
    if not all((config.torso_frame, *config.foot_frames)) or any(
        f.startswith("frames.") for f in bad
    ):
        return None, problems + _mesh_problems(mesh_files_of(config))
    known = set(model.names)

    def stand_in(override: dict[str, float]) -> dict[str, float]:
        usable = {
            k: v
            for k, v in override.items()
            if is_actuator_limit(v) and (k in known or k == "default")
        }
        return {"default": 1.0, **usable}

    try:
        robot = Robot(
            dataclasses.replace(
                config,
                postures={},
                arm_joints=tuple(j for j in config.arm_joints if j in known),
                armature_kg_m2={k: v for k, v in config.armature_kg_m2.items() if k in known},
                torque_limit_nm=stand_in(config.torque_limit_nm),
                speed_limit_rad_s=stand_in(config.speed_limit_rad_s),
            )
        )
    except RobotModelError as e:  # not a biped, or a joint that is not revolute
        return None, [*problems, _problem_of_error(e), *_mesh_problems(mesh_files_of(config))]
    checked = CheckedRobot(
        config=config,
        robot=robot,
        model_torque_nm=np.array(model.effortLimit[JOINTS_V]),
        model_speed_rad_s=np.array(model.velocityLimit[JOINTS_V]),
        bad_fields=bad,
    )
    return checked, problems


def check_robot_config(path: str | Path) -> list[Problem]:
    """Every problem of the robot config at ``path`` (a file or a built-in robot's name).

    Returns:
        The problems, in one pass: the config's bad fields and the names its model lacks,
        then those of :data:`CHECKS` in their order (the checks that the bad fields leave
        possible); empty when the robot is fit to jump.
    """
    try:
        loaded, problems = _load(resolve_robot(path))
    except ArmswingError as e:
        return [_problem_of_error(e)]
    if loaded is None:
        return problems
    for _, check in CHECKS:
        problems += check(loaded)
    return problems


def run_robot_check(args: argparse.Namespace) -> int:
    """``armswing robot check CONFIG``: print each problem, exit 2 if any, else 0."""
    problems = check_robot_config(args.config)
    if not problems:
        print(f"{args.config}: ok ({len(CHECKS)} checks)")
        return 0
    for problem in problems:
        print(problem.line(args.config))
    return 2


__all__ = [
    "CHECKS",
    "CORNER_Z_TOL_M",
    "FLYWHEEL_CANCEL_FRACTION",
    "FOOTPRINT_TOL_M",
    "SAME_TILT_TOL",
    "SOLE_HEIGHT_TOL_M",
    "TORSO_AXES_TOL_RAD",
    "CheckedRobot",
    "FootGeometry",
    "Problem",
    "check_robot_config",
    "run_robot_check",
]
