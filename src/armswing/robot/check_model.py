"""What the checks of ``armswing robot check`` share (:mod:`armswing.robot.check`): the
loaded robot they look at (:class:`CheckedRobot`: the config, the Robot, on demand its
MuJoCo model and each foot's geometry), the :class:`Problem` they report, and their
tolerances.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np
import pinocchio as pin

from armswing.robot.config import RobotConfig
from armswing.robot.info import JOINTS_Q
from armswing.robot.mujoco_model import build_mujoco_spec, foot_body_and_placement
from armswing.robot.packages import MeshFile, mesh_files, package_search_dirs
from armswing.robot.robot import Robot

SOLE_HEIGHT_TOL_M = 0.005
FOOTPRINT_TOL_M = 0.01
CORNER_Z_TOL_M = 1e-6
FLYWHEEL_CANCEL_FRACTION = 0.05
SAME_TILT_TOL = 1e-6
FOOT_FIELDS = ("frames.left_foot", "frames.right_foot")
TORSO_AXES_TOL_RAD = 0.1


@dataclass(frozen=True)
class Problem:
    """One thing a jump would trip over.

    Attributes:
        field: The robot config field to fix (``frames.left_foot``, ``postures.crouch``,
            ``model`` for the model file itself, ...).
        message: What is wrong and what would be right.
    """

    field: str
    message: str

    def line(self, config: str) -> str:
        return f"armswing: {config}: {self.field}: {self.message}"


@dataclass(frozen=True)
class FootGeometry:
    """The bounding box of a foot body's geoms in the foot frame [m]."""

    lower: np.ndarray
    upper: np.ndarray
    geoms: int


@dataclass
class CheckedRobot:
    """What the checks share: the config, the robot and, on demand, its MuJoCo model."""

    config: RobotConfig
    robot: Robot
    model_torque_nm: np.ndarray
    model_speed_rad_s: np.ndarray
    bad_fields: frozenset[str] = frozenset()

    def reported(self, prefix: str) -> bool:
        """Whether the loader already reported a field at or below ``prefix`` (whose value
        is then a stand-in that the checks must not judge)."""
        return any(f == prefix or f.startswith(f"{prefix}.") for f in self.bad_fields)

    @cached_property
    def meshes(self) -> list[MeshFile]:
        return mesh_files_of(self.config)

    @cached_property
    def simulated(self) -> tuple[mujoco.MjModel | None, list[FootGeometry | None], str]:
        """The compiled simulation model, each foot's geometry, or why it did not compile."""
        if any(m.resolved is None for m in self.meshes):
            return None, [None, None], ""
        try:
            spec = build_mujoco_spec(self.robot, floor=False)
            feet = [foot_body_and_placement(self.robot, spec, f) for f in range(2)]
            model = spec.compile()
        except Exception as e:  # MuJoCo raises ValueError; a missing name, None
            text = str(e).strip().splitlines()
            return None, [None, None], text[0] if text else type(e).__name__
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        geometry = [
            foot_geometry(model, data, model.body(body.name).id, placement)
            for body, placement in feet
        ]
        return model, geometry, ""

    def posture_q(self, name: str) -> np.ndarray:
        """``q`` of a posture (unknown joints left out), base at the origin, upright."""
        robot = self.robot
        q = pin.neutral(robot.model)
        known = {j: v for j, v in self.config.postures[name].items() if j in robot.joint_names}
        q[JOINTS_Q] = robot.joint_vector(known)
        return q

    def sole_z_axes(self, name: str) -> list[np.ndarray]:
        """World z axis of each foot frame at a posture."""
        data = self.robot.model.createData()
        pin.framesForwardKinematics(self.robot.model, data, self.posture_q(name))
        return [np.array(data.oMf[f].rotation[:, 2]) for f in self.robot.foot_frame_ids]


def mesh_files_of(config: RobotConfig) -> list[MeshFile]:
    """The model's mesh files, resolved where they exist."""
    try:
        spec = mujoco.MjSpec.from_file(str(config.model_path))
    except Exception:
        return []  # the ``mujoco`` check reports an unreadable model
    return mesh_files(spec, package_search_dirs(config.package_dirs))


def tilt_rad(z_axis: np.ndarray) -> float:
    return float(np.arccos(np.clip(z_axis[2], -1.0, 1.0)))


def foot_geometry(
    model: mujoco.MjModel, data: mujoco.MjData, foot_body: int, foot_in_body: pin.SE3
) -> FootGeometry | None:
    """Bounding box, in the foot frame, of the geoms rigidly on ``foot_body`` (its own and
    those of jointless bodies below it), armswing's contact spheres left out."""
    rb = data.xmat[foot_body].reshape(3, 3)
    pb = data.xpos[foot_body]
    rf = foot_in_body.rotation
    pf = foot_in_body.translation
    lows, highs = [], []
    for g in range(model.ngeom):
        if model.geom(g).name.startswith("armswing_"):
            continue
        b = int(model.geom_bodyid[g])
        while b != foot_body and b > 0 and model.body_jntnum[b] == 0:
            b = int(model.body_parentid[b])
        if b != foot_body:
            continue
        # Geom pose in the foot frame.
        R = rf.T @ rb.T @ data.geom_xmat[g].reshape(3, 3)
        p = rf.T @ (rb.T @ (data.geom_xpos[g] - pb) - pf)
        size = model.geom_size[g]
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        if kind == mujoco.mjtGeom.mjGEOM_MESH:
            adr = model.mesh_vertadr[model.geom_dataid[g]]
            num = model.mesh_vertnum[model.geom_dataid[g]]
            points = p + model.mesh_vert[adr : adr + num] @ R.T
            lows.append(points.min(axis=0))
            highs.append(points.max(axis=0))
            continue
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            half = np.abs(R) @ size
        elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            half = np.full(3, size[0])
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            half = np.abs(R[:, 2]) * size[1] + size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            a = R[:, 2]
            half = np.abs(a) * size[1] + size[0] * np.sqrt(np.clip(1.0 - a**2, 0.0, 1.0))
        elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            half = np.sqrt(((R * size) ** 2).sum(axis=1))
        else:  # MuJoCo's own box of the geom, in the geom frame
            centre, box = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            p = p + R @ centre
            half = np.abs(R) @ box
        lows.append(p - half)
        highs.append(p + half)
    if not lows:
        return None
    return FootGeometry(np.min(lows, axis=0), np.max(highs, axis=0), len(lows))
