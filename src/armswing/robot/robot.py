"""The :class:`Robot`: one biped model (Pinocchio) built from a robot config.

Pinocchio conventions used throughout armswing (the controller's side):

- ``q = [p_base_in_world (3), quat_base_to_world (x, y, z, w), joint angles (nu)]``
- ``v = [v_base_in_base (3), omega_base_in_base (3), joint rates (nu)]``

The MuJoCo side and the maps between the two are in
:mod:`armswing.robot.mujoco_model`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from armswing.errors import RobotModelError
from armswing.robot.config import RobotConfig, load_robot_config
from armswing.robot.info import BASE_NV, JOINTS_Q, JOINTS_V

FLAT_FOOT_TOL_RAD = 1e-6


@dataclass(frozen=True)
class ActuatorLimits:
    """Per-joint actuator limits, in the order of :attr:`Robot.joint_names`.

    Attributes:
        torque_nm: Peak torque [N m], shape (nu,).
        speed_rad_s: No-load speed [rad/s], shape (nu,).
        torque_speed_knee: Fraction of the no-load speed up to which peak torque is
            available; above it the available torque falls linearly to zero.
    """

    torque_nm: np.ndarray
    speed_rad_s: np.ndarray
    torque_speed_knee: float


def _load_pinocchio_model(path: Path) -> pin.Model:
    if not path.is_file():
        raise RobotModelError(
            f"robot model file '{path}' does not exist: expected a URDF or MJCF file"
        )
    try:
        if path.suffix.lower() == ".urdf":
            model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        else:
            model = pin.buildModelFromMJCF(str(path))
    except Exception as e:  # Pinocchio raises bare ValueError/RuntimeError
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise RobotModelError(f"robot model file '{path}' could not be read: {first}") from None
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise RobotModelError(
            f"robot model file '{path}' is not a floating-base robot: expected a free joint at "
            "its root (MJCF: <freejoint/> in the root body; URDF: added by armswing)"
        )
    return model


def is_actuator_limit(value: float) -> bool:
    """A usable peak torque or no-load speed: > 0 and finite (below 1e10)."""
    return bool(0.0 < value < 1e10)


def actuator_limit_values(
    joint_names: tuple[str, ...], from_model: np.ndarray, override: dict[str, float]
) -> np.ndarray:
    """Per joint, the config's value (its name, else ``default`` where the model gives no
    usable limit) over the model file's; entries failing :func:`is_actuator_limit` are
    missing."""
    out = np.array(from_model, dtype=float)
    for i, name in enumerate(joint_names):
        if name in override:
            out[i] = override[name]
        elif "default" in override and not is_actuator_limit(out[i]):
            out[i] = override["default"]
    return out


def name_problems(config: RobotConfig, model: pin.Model) -> list[RobotModelError]:
    """Every frame and joint name of ``config`` that ``model`` lacks, one error each: the
    frames, ``arms.joints``, each posture, the ``[actuators]`` tables (a name the config
    left empty, already reported by its loader, is not looked for)."""
    src = config.source_path
    names = [model.names[j] for j in range(2, model.njoints)]
    out = []
    frames = {
        "frames.torso": config.torso_frame,
        "frames.left_foot": config.foot_frames[0],
        "frames.right_foot": config.foot_frames[1],
    }
    for field, frame in frames.items():
        if frame and not model.existFrame(frame):
            available = sorted({f.name for f in model.frames if f.name != "universe"})
            out.append(
                RobotModelError(
                    f"{src}: field '{field}' = '{frame}' is not a frame of "
                    f"'{config.model_path.name}'; frames are {available}"
                )
            )
    joint_fields: dict[str, list[str]] = {"arms.joints": list(config.arm_joints)}
    for name, posture in config.postures.items():
        joint_fields[f"postures.{name}"] = list(posture)
    for table, values in (
        ("armature_kg_m2", config.armature_kg_m2),
        ("peak_torque_nm", config.torque_limit_nm),
        ("max_speed_rad_s", config.speed_limit_rad_s),
    ):
        joint_fields[f"actuators.{table}"] = [k for k in values if k != "default"]
    for field, joints in joint_fields.items():
        unknown = [j for j in joints if j not in names]
        if unknown:
            out.append(
                RobotModelError(
                    f"{src}: field '{field}' names unknown joint(s) {unknown}; the model "
                    f"'{config.model_path.name}' has {names}"
                )
            )
    return out


class Robot:
    """A floating-base biped with arms, as Pinocchio sees it.

    Attributes:
        config: The robot config it was built from.
        model: Pinocchio model (free-flyer root, ``nu`` revolute joints).
        data: Pinocchio data for ``model`` (scratch space of the owner of this Robot).
        joint_names: Actuated joints in Pinocchio order; the order of every ``(nu,)`` vector.
        limits: Actuator limits.
        position_lower_rad, position_upper_rad: Joint ranges, shape (nu,).
        torso_frame_id, foot_frame_ids: Pinocchio frame ids.
        arm_mask: Boolean mask over ``joint_names`` of the arm joints.
        swing_mask: Boolean mask over ``joint_names`` of the flywheel (swing) joints.
        mass_kg: Total mass.
    """

    def __init__(self, config: RobotConfig, arm_mass_scale: float = 1.0) -> None:
        self.config = config
        model = _load_pinocchio_model(config.model_path)
        src = config.source_path
        names = tuple(model.names[j] for j in range(2, model.njoints))
        for j in range(2, model.njoints):
            if model.joints[j].nq != 1 or model.joints[j].nv != 1:
                raise RobotModelError(
                    f"robot model file '{config.model_path}': joint '{model.names[j]}' is a "
                    f"{model.joints[j].shortname()}; armswing expects 1-DoF revolute joints"
                )
        self.joint_names = names
        self.nu = len(names)
        self.nq = model.nq
        self.nv = model.nv

        problems = name_problems(config, model)
        if problems:
            raise problems[0]

        self.torso_frame_id = model.getFrameId(config.torso_frame)
        self.foot_frame_ids = tuple(model.getFrameId(f) for f in config.foot_frames)
        self._check_biped(model)

        for i, name in enumerate(names):
            model.armature[BASE_NV + i] = config.armature_kg_m2.get(
                name, config.armature_default_kg_m2
            )
        self.limits = ActuatorLimits(
            torque_nm=self._limit(
                model.effortLimit[JOINTS_V], config.torque_limit_nm, "peak_torque_nm"
            ),
            speed_rad_s=self._limit(
                model.velocityLimit[JOINTS_V], config.speed_limit_rad_s, "max_speed_rad_s"
            ),
            torque_speed_knee=config.torque_speed_knee,
        )
        self.position_lower_rad = np.array(model.lowerPositionLimit[JOINTS_Q])
        self.position_upper_rad = np.array(model.upperPositionLimit[JOINTS_Q])
        self.arm_mask = np.array([n in config.arm_joints for n in names])
        self.arm_mass_scale = float(arm_mass_scale)
        self.joint_mass_scale = arm_mass_redistribution(
            model, self.arm_mask, model.frames[self.torso_frame_id].parentJoint, arm_mass_scale, src
        )
        for j in range(1, model.njoints):
            s = float(self.joint_mass_scale[j])
            if s != 1.0:
                inertia = model.inertias[j]
                model.inertias[j] = pin.Inertia(
                    s * inertia.mass, inertia.lever, s * inertia.inertia
                )
        if arm_mass_scale != 1.0:
            # The arm joints carry arm_mass_scale times the mass: their torques scale with it.
            torques = self.limits.torque_nm.copy()
            torques[self.arm_mask] *= arm_mass_scale
            self.limits = ActuatorLimits(
                torque_nm=torques,
                speed_rad_s=self.limits.speed_rad_s,
                torque_speed_knee=self.limits.torque_speed_knee,
            )
        model.effortLimit[JOINTS_V] = self.limits.torque_nm
        model.velocityLimit[JOINTS_V] = self.limits.speed_rad_s
        self.swing_mask = np.array([n in config.swing_joints for n in names])
        self.model = model
        self.data = model.createData()
        self.mass_kg = float(pin.computeTotalMass(model))
        self._postures = {
            name: self._place_on_ground(name, p) for name, p in config.postures.items()
        }

    def _limit(self, from_model: np.ndarray, override: dict[str, float], field: str) -> np.ndarray:
        out = actuator_limit_values(self.joint_names, from_model, override)
        for i, name in enumerate(self.joint_names):
            if not is_actuator_limit(out[i]):
                raise RobotModelError(
                    f"{self.config.source_path}: joint '{name}' has no finite {field}: give it in "
                    f"the model file (URDF <limit effort=... velocity=...>) or in 'actuators.{field}'"
                )
        return out

    def _check_biped(self, model: pin.Model) -> None:
        """Both feet must hang from the floating base on separate chains (two legs)."""
        chains = [
            set(model.supports[model.frames[f].parentJoint]) - {0, 1} for f in self.foot_frame_ids
        ]
        if not chains[0] or not chains[1] or chains[0] & chains[1]:
            raise RobotModelError(
                f"{self.config.source_path}: the foot frames {list(self.config.foot_frames)} must "
                "lie on two separate legs below the floating base; this model is not a biped"
            )

    # ------------------------------------------------------------------ postures
    def frame_support_mask(self, frame_id: int) -> np.ndarray:
        """(nv,) booleans: the velocity coordinates that move the frame (its supporting joints)."""
        model = self.model
        mask = np.zeros(model.nv, dtype=bool)
        for joint_id in model.supports[model.frames[frame_id].parentJoint]:
            joint = model.joints[joint_id]
            if joint.nv > 0:
                mask[joint.idx_v : joint.idx_v + joint.nv] = True
        return mask

    def joint_vector(self, angles_rad: dict[str, float]) -> np.ndarray:
        """Joint angles (nu,) from a name -> angle table; joints not named are 0."""
        out = np.zeros(self.nu)
        for name, value in angles_rad.items():
            out[self.joint_names.index(name)] = value
        return out

    def _place_on_ground(self, name: str, angles_rad: dict[str, float]) -> np.ndarray:
        """Configuration with the given joint angles, torso upright, soles flat on z = 0.

        The base is placed so that the midpoint of the two sole frames is at x = y = 0 and
        the lowest sole corner touches z = 0.
        """
        q = pin.neutral(self.model)
        q[JOINTS_Q] = self.joint_vector(angles_rad)
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        for fid, fname in zip(self.foot_frame_ids, self.config.foot_frames, strict=True):
            z_axis = data.oMf[fid].rotation[:, 2]
            tilt = float(np.arccos(np.clip(z_axis[2], -1.0, 1.0)))
            if tilt > FLAT_FOOT_TOL_RAD:
                raise RobotModelError(
                    f"{self.config.source_path}: posture '{name}' tilts sole '{fname}' by "
                    f"{tilt:.4f} rad; postures must keep both soles flat (e.g. ankle pitch = "
                    "-(hip pitch + knee))"
                )
        corners_z = [
            (data.oMf[fid].act(c))[2]
            for fid in self.foot_frame_ids
            for c in self.config.corners_in_foot_m
        ]
        mid = 0.5 * (
            data.oMf[self.foot_frame_ids[0]].translation
            + data.oMf[self.foot_frame_ids[1]].translation
        )
        q[0] -= mid[0]
        q[1] -= mid[1]
        q[2] -= min(corners_z)
        return q

    def posture(self, name: str) -> np.ndarray:
        """Configuration ``q`` (nq,) of a named posture of the config, feet flat on the ground."""
        if name not in self._postures:
            raise RobotModelError(
                f"{self.config.source_path}: no posture '{name}'; postures are {sorted(self._postures)}"
            )
        return self._postures[name].copy()

    def posture_names(self) -> list[str]:
        return sorted(self._postures)


def arm_mass_redistribution(
    model: pin.Model,
    arm_mask: np.ndarray,
    torso_joint_id: int,
    arm_mass_scale: float,
    source: object = "<robot>",
) -> np.ndarray:
    """Per Pinocchio joint, the factor on its body's mass and inertia that makes the arms
    ``arm_mass_scale`` times heavier, the mass taken from the torso (total mass unchanged).

    The arms are every body on or below an arm joint; the torso is the body of the torso
    frame's joint. Each body's mass and rotational inertia are scaled together (the same
    shape, denser), so its centre of mass does not move.

    Raises:
        RobotModelError: the scale is not > 0, or the torso is lighter than the moved mass.
    """
    scale = np.ones(model.njoints)
    if (
        isinstance(arm_mass_scale, bool)
        or not (isinstance(arm_mass_scale, int | float) and math.isfinite(arm_mass_scale))
        or arm_mass_scale <= 0.0
    ):
        raise RobotModelError(f"arm_mass_scale must be a number > 0, got {arm_mass_scale!r}")
    if arm_mass_scale == 1.0:
        return scale
    arm_roots = {2 + i for i in np.flatnonzero(arm_mask)}
    arm_joints = [j for j in range(2, model.njoints) if arm_roots & set(model.supports[j])]
    arm_mass = sum(model.inertias[j].mass for j in arm_joints)
    torso_mass = model.inertias[torso_joint_id].mass
    moved = (arm_mass_scale - 1.0) * arm_mass
    if torso_joint_id in arm_joints or moved >= torso_mass:
        raise RobotModelError(
            f"{source}: arm_mass_scale {arm_mass_scale:g} moves {moved:.2f} kg into the arms "
            f"({arm_mass:.2f} kg) but the torso has {torso_mass:.2f} kg; use a scale below "
            f"{1.0 + torso_mass / max(arm_mass, 1e-12):.2f}"
        )
    scale[arm_joints] = arm_mass_scale
    scale[torso_joint_id] = (torso_mass - moved) / torso_mass
    return scale


def load_robot(path: str | Path | None = None, arm_mass_scale: float = 1.0) -> Robot:
    """Load a robot from its config TOML (default: Purple), its arms ``arm_mass_scale``
    times heavier (:func:`arm_mass_redistribution`)."""
    return Robot(load_robot_config(path), arm_mass_scale=arm_mass_scale)
