"""The MuJoCo model of a :class:`~armswing.robot.robot.Robot`, and the maps between engines.

MuJoCo reads the same model file as Pinocchio (MJCF directly, URDF through
``mujoco.MjSpec``, which adds the free joint), so the simulated robot is the
controller's robot. ``package://`` mesh files are pointed at their files first
(:mod:`armswing.robot.packages`). armswing then adds, through the spec:

- the same joint armature as the Pinocchio model, and no joint damping or friction;
- contact: one small sphere at each sole corner of the config, its lowest point on the
  corner (centre one radius above the sole plane), the only geoms that collide (with the
  floor), so that contact happens where the controller expects it;
- one torque motor (``<motor>``, gear 1) per actuated joint, no position servos;
- a floor plane, a light and a tracking camera.

Conventions (MuJoCo side) and the map to Pinocchio's (see :mod:`armswing.robot.robot`):

==========================  ==============================  ===========================
quantity                    MuJoCo                          Pinocchio
==========================  ==============================  ===========================
base position               ``qpos[0:3]`` world             ``q[0:3]`` world
base orientation            ``qpos[3:7]`` (w, x, y, z)      ``q[3:7]`` (x, y, z, w)
base linear velocity        ``qvel[0:3]`` in world          ``v[0:3]`` in base frame
base angular velocity       ``qvel[3:6]`` in base frame     ``v[3:6]`` in base frame
joints                      by name (``jnt_qposadr``)       by name (``idx_q``)
==========================  ==============================  ===========================

So ``v_pin = T(q) v_mj`` with ``T = blkdiag(R^T, I_3, P)``, ``R`` the base rotation and
``P`` the joint permutation, and, by virtual power, the generalised forces map as
``f_mj = T^T f_pin``. Hence ``M_mj = T^T M_pin T`` and
``h_mj = T^T (h_pin + M_pin c)`` with ``c = dT/dt v_mj = [-omega x v_base; 0]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from armswing.errors import RobotModelError
from armswing.robot.info import (
    BASE_ANGULAR_V,
    BASE_LINEAR_V,
    BASE_NQ,
    BASE_NV,
    BASE_POSITION_Q,
    BASE_QUATERNION_Q,
    JOINTS_Q,
    JOINTS_V,
)
from armswing.robot.packages import (
    describe_unresolved,
    package_search_dirs,
    resolve_package_meshes,
)
from armswing.robot.robot import Robot

CORNER_SPHERE_RADIUS_M = 0.005
FLOOR_NAME = "floor"
FLOOR_BODY_NAME = "armswing_floor_body"


@dataclass(frozen=True)
class IndexMap:
    """Index maps between MuJoCo and Pinocchio vectors of one robot.

    Attributes:
        free_qpos_adr: First ``qpos`` index of the free joint.
        free_dof_adr: First ``qvel`` index of the free joint.
        joint_qpos_adr: (nu,) ``qpos`` index of each joint of ``Robot.joint_names``.
        joint_dof_adr: (nu,) ``qvel`` index of each joint of ``Robot.joint_names``.
        actuator_ids: (nu,) MuJoCo actuator driving each joint of ``Robot.joint_names``.
        foot_body_ids: MuJoCo body carrying each foot frame.
        corner_geom_ids: (2, n_corners) contact-sphere geoms of each foot.
        floor_geom_id: The floor plane (-1 when built without floor).
        floor_mocap_id: Mocap index of the floor's body: ``data.mocap_pos[floor_mocap_id]``
            sets the floor's height (-1 without floor).
    """

    free_qpos_adr: int
    free_dof_adr: int
    joint_qpos_adr: np.ndarray
    joint_dof_adr: np.ndarray
    actuator_ids: np.ndarray
    foot_body_ids: tuple[int, int]
    corner_geom_ids: np.ndarray
    floor_geom_id: int
    floor_mocap_id: int


def _body_of_joint(spec: mujoco.MjSpec, joint_name: str) -> mujoco.MjsBody:
    joint = spec.joint(joint_name)
    if joint is None:
        raise KeyError(joint_name)
    return joint.parent


def corner_name(foot: int, corner: int) -> str:
    return f"armswing_contact_{'lr'[foot]}{corner}"


def foot_body_and_placement(
    robot: Robot, spec: mujoco.MjSpec, foot: int
) -> tuple[mujoco.MjsBody, pin.SE3]:
    """The spec's body carrying foot frame ``foot`` (0 left, 1 right) and the frame's
    placement in that body's frame."""
    model_pin = robot.model
    frame = model_pin.frames[robot.foot_frame_ids[foot]]
    body = _body_of_joint(spec, model_pin.names[frame.parentJoint])
    # MuJoCo's body frame is Pinocchio's BODY frame of the same name (which, in MJCF,
    # may be offset from the joint frame by the joint's pos).
    body_frame = model_pin.frames[model_pin.getFrameId(body.name, pin.BODY)]
    return body, body_frame.placement.actInv(frame.placement)


def build_mujoco_spec(
    robot: Robot, timestep_s: float = 0.0005, floor: bool = True
) -> mujoco.MjSpec:
    """The MuJoCo spec of ``robot``: its model file plus contact, motors, floor (see module doc).

    Raises:
        RobotModelError: a ``package://`` mesh file is in none of the package directories.
    """
    cfg = robot.config
    spec = mujoco.MjSpec.from_file(str(cfg.model_path))
    unresolved = resolve_package_meshes(spec, package_search_dirs(cfg.package_dirs))
    if unresolved:
        raise RobotModelError(f"{cfg.source_path}: {describe_unresolved(unresolved[0])}")
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = False
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    model_pin = robot.model
    if cfg.model_path.suffix.lower() == ".urdf":
        # The URDF root link becomes the first body below the world: give it the free joint.
        root_body = spec.worldbody.first_body()
        root_body.add_freejoint(name="armswing_root")
    for actuator in list(spec.actuators):
        spec.delete(actuator)
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
        geom.group = 1
    for i, name in enumerate(robot.joint_names):
        joint = spec.joint(name)
        joint.armature = float(model_pin.armature[BASE_NV + i])
        joint.damping = [0.0, 0.0, 0.0]
        joint.frictionloss = 0.0
        joint.stiffness = [0.0, 0.0, 0.0]
        limit = float(robot.limits.torque_nm[i])
        spec.add_actuator(
            name=f"armswing_motor_{name}",
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gainprm=[1.0] + [0.0] * 9,
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            ctrlrange=[-limit, limit],
        )
    for foot in range(2):
        body, foot_in_body = foot_body_and_placement(robot, spec, foot)
        for c, corner in enumerate(cfg.corners_in_foot_m):
            # Sphere centre one radius above the sole plane: its lowest point is the corner.
            pos = foot_in_body.act(corner + np.array([0.0, 0.0, CORNER_SPHERE_RADIUS_M]))
            body.add_geom(
                name=corner_name(foot, c),
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[CORNER_SPHERE_RADIUS_M, 0, 0],
                pos=pos.tolist(),
                contype=1,
                conaffinity=0,
                condim=3,
                friction=[cfg.friction, 0.005, 0.0001],
                mass=0.0,
                group=2,
                rgba=[0.9, 0.2, 0.2, 1.0],
            )
    if floor:
        tex = spec.add_texture(
            name="armswing_grid",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            width=256,
            height=256,
            rgb1=[0.82, 0.84, 0.88],
            rgb2=[0.70, 0.72, 0.76],
        )
        del tex
        spec.add_material(
            name="armswing_floor", texrepeat=[4, 4], textures=["", "armswing_grid"] + [""] * 8
        )
        # The floor hangs on a mocap body so that its height can change during a run (a
        # step): geoms of the world body itself are placed once, at compile time.
        floor_body = spec.worldbody.add_body(name=FLOOR_BODY_NAME, mocap=True)
        floor_body.add_geom(
            name=FLOOR_NAME,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[5.0, 5.0, 0.1],
            contype=1,
            conaffinity=1,
            condim=3,
            friction=[cfg.friction, 0.005, 0.0001],
            material="armswing_floor",
        )
        spec.worldbody.add_light(pos=[0, -1.0, 3.0], dir=[0, 0.3, -1.0], diffuse=[0.8, 0.8, 0.8])
    return spec


def build_mujoco_model(
    robot: Robot, timestep_s: float = 0.0005, floor: bool = True
) -> tuple[mujoco.MjModel, IndexMap]:
    """Compile the MuJoCo model of ``robot`` and its :class:`IndexMap`."""
    spec = build_mujoco_spec(robot, timestep_s=timestep_s, floor=floor)
    model = spec.compile()
    scale = body_scales_of_joints(robot, model)
    if np.any(scale != 1.0):
        scale_body_masses(model, scale)
    return model, index_map(robot, model)


def body_scales_of_joints(robot: Robot, model: mujoco.MjModel) -> np.ndarray:
    """(nbody,) the robot's per-joint mass factors (:attr:`Robot.joint_mass_scale`) on the
    MuJoCo bodies: each body takes the factor of the nearest jointed body at or above it,
    which is how Pinocchio lumps bodies without a joint into their parent joint's inertia."""
    out = np.ones(model.nbody)
    by_name = {
        robot.model.names[j]: float(robot.joint_mass_scale[j])
        for j in range(1, robot.model.njoints)
    }
    for b in range(1, model.nbody):
        a = b
        while a > 0 and model.body_jntnum[a] == 0:
            a = int(model.body_parentid[a])
        if a == 0:
            continue
        joint = int(model.body_jntadr[a])
        if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
            out[b] = float(robot.joint_mass_scale[1])
        else:
            out[b] = by_name.get(model.joint(joint).name, 1.0)
    return out


def scale_body_masses(
    model: mujoco.MjModel, mass_scale: np.ndarray, inertia_scale: np.ndarray | None = None
) -> None:
    """Scale each body's mass and rotational inertia by ``mass_scale`` (nbody,) (and the
    inertia once more by ``inertia_scale``), then recompute MuJoCo's derived constants."""
    model.body_mass[:] = model.body_mass * mass_scale
    factor = mass_scale if inertia_scale is None else mass_scale * inertia_scale
    model.body_inertia[:] = model.body_inertia * factor[:, None]
    data = mujoco.MjData(model)
    mujoco.mj_setConst(model, data)


def index_map(robot: Robot, model: mujoco.MjModel) -> IndexMap:
    """Name-based index maps between ``model`` (MuJoCo) and ``robot`` (Pinocchio)."""
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise ValueError(f"expected one free joint in the MuJoCo model, found {len(free)}")
    jids = [model.joint(n).id for n in robot.joint_names]
    act = [model.actuator(f"armswing_motor_{n}").id for n in robot.joint_names]
    feet = []
    for fid in robot.foot_frame_ids:
        joint_name = robot.model.names[robot.model.frames[fid].parentJoint]
        feet.append(int(model.jnt_bodyid[model.joint(joint_name).id]))
    n_corners = len(robot.config.corners_in_foot_m)
    corners = np.array(
        [[model.geom(corner_name(f, c)).id for c in range(n_corners)] for f in range(2)]
    )
    floor_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_NAME)
    return IndexMap(
        free_qpos_adr=int(model.jnt_qposadr[free[0]]),
        free_dof_adr=int(model.jnt_dofadr[free[0]]),
        joint_qpos_adr=np.array([model.jnt_qposadr[j] for j in jids]),
        joint_dof_adr=np.array([model.jnt_dofadr[j] for j in jids]),
        actuator_ids=np.array(act),
        foot_body_ids=(feet[0], feet[1]),
        corner_geom_ids=corners,
        floor_geom_id=int(floor_id),
        floor_mocap_id=int(model.body_mocapid[model.geom_bodyid[floor_id]])
        if floor_id >= 0
        else -1,
    )


def pin_state_from_mujoco(
    imap: IndexMap, qpos: np.ndarray, qvel: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio ``(q, v)`` from MuJoCo ``(qpos, qvel)`` (see the module's table)."""
    a, d = imap.free_qpos_adr, imap.free_dof_adr
    nu = len(imap.joint_qpos_adr)
    q = np.empty(BASE_NQ + nu)
    v = np.empty(BASE_NV + nu)
    q[BASE_POSITION_Q] = qpos[a : a + 3]
    w, x, y, z = qpos[a + 3 : a + 7]
    q[BASE_QUATERNION_Q] = (x, y, z, w)
    rotation_base_to_world = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    v[BASE_LINEAR_V] = rotation_base_to_world.T @ qvel[d : d + 3]
    v[BASE_ANGULAR_V] = qvel[d + 3 : d + 6]
    q[JOINTS_Q] = qpos[imap.joint_qpos_adr]
    v[JOINTS_V] = qvel[imap.joint_dof_adr]
    return q, v


def mujoco_state_from_pin(
    imap: IndexMap, q: np.ndarray, v: np.ndarray, nq_mj: int, nv_mj: int
) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo ``(qpos, qvel)`` of sizes ``nq_mj, nv_mj`` from Pinocchio ``(q, v)``."""
    a, d = imap.free_qpos_adr, imap.free_dof_adr
    qpos = np.zeros(nq_mj)
    qvel = np.zeros(nv_mj)
    qpos[a : a + 3] = q[BASE_POSITION_Q]
    x, y, z, w = q[BASE_QUATERNION_Q]
    qpos[a + 3 : a + 7] = (w, x, y, z)
    rotation_base_to_world = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    qvel[d : d + 3] = rotation_base_to_world @ v[BASE_LINEAR_V]
    qvel[d + 3 : d + 6] = v[BASE_ANGULAR_V]
    qpos[imap.joint_qpos_adr] = q[JOINTS_Q]
    qvel[imap.joint_dof_adr] = v[JOINTS_V]
    return qpos, qvel


def velocity_map(imap: IndexMap, q: np.ndarray, nv_mj: int) -> np.ndarray:
    """The matrix ``T`` (nv_pin, nv_mj) with ``v_pin = T v_mj`` at configuration ``q``."""
    nu = len(imap.joint_dof_adr)
    T = np.zeros((BASE_NV + nu, nv_mj))
    d = imap.free_dof_adr
    x, y, z, w = q[BASE_QUATERNION_Q]
    rotation_base_to_world = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    T[BASE_LINEAR_V, d : d + 3] = rotation_base_to_world.T
    T[BASE_ANGULAR_V, d + 3 : d + 6] = np.eye(3)
    T[BASE_NV + np.arange(nu), imap.joint_dof_adr] = 1.0
    return T
