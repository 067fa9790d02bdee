"""The MuJoCo backend: torque motors through the actuator model, 1 kHz control.

The model comes from :func:`armswing.robot.mujoco_model.build_mujoco_model` (timestep
0.5 ms). Each control step holds the commanded torques for ``substeps`` physics steps
(default 2: 1 kHz control on the 0.5 ms model). The command goes through the robot's
:class:`~armswing.robot.actuator.ActuatorModel` (peak torque, torque-speed limit at the joint
speeds of the step's start) before ``d.ctrl``; the motors have gear 1 and no servo.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numba
import numpy as np
import pinocchio as pin

from armswing.errors import ConfigError, SimulationError
from armswing.robot.actuator import ActuatorConfig, ActuatorModel
from armswing.robot.info import BASE_LINEAR_V, BASE_QUATERNION_Q
from armswing.robot.mujoco_model import (
    IndexMap,
    build_mujoco_model,
    mujoco_state_from_pin,
    scale_body_masses,
)
from armswing.robot.robot import Robot
from armswing.sim.backend import Backend, Observation, Push


@dataclass(frozen=True)
class SimConfig:
    """Settings of the MuJoCo backend.

    Attributes:
        timestep_s: Physics step [s] (the model's default 0.5 ms).
        substeps: Physics steps per control step (control period = substeps * timestep).
        ground_height_m: Height of the floor plane [m] (shifts the ground, e.g. for a step).
        actuators: Actuator model options.
        mass_scale: Every simulated body's mass and inertia times this; the controller's
            model keeps the nominal (a model mismatch).
        inertia_scale: Every simulated body's rotational inertia times this, on top.
        body_mass_scale: ``(body name, factor)`` pairs: that body's mass and inertia times
            the factor, on top of ``mass_scale``.
        friction: Simulated friction coefficient of the floor and the sole spheres; None
            keeps the robot config's (the controller's).
    """

    timestep_s: float = 0.0005
    substeps: int = 2
    ground_height_m: float = 0.0
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig)
    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    body_mass_scale: tuple[tuple[str, float], ...] = ()
    friction: float | None = None

    def __post_init__(self) -> None:
        if self.timestep_s <= 0.0 or self.substeps < 1:
            raise SimulationError(
                f"SimConfig needs timestep_s > 0 and substeps >= 1, got {self.timestep_s}, "
                f"{self.substeps}"
            )


def standing_on_ground(q: np.ndarray, ground_height_m: float = 0.0) -> np.ndarray:
    """``q`` (a robot posture with soles on z = 0) moved onto a floor at ``ground_height_m``.

    MuJoCo's corner spheres have their lowest point at the sole corners
    (:mod:`armswing.robot.mujoco_model`), so a posture with soles on z = 0 touches the floor.
    """
    out = np.array(q, dtype=float)
    out[2] += ground_height_m
    return out


class MujocoBackend(Backend):
    """The robot in MuJoCo behind the :class:`Backend` interface.

    Args:
        robot: The robot (its model file is the one MuJoCo loads).
        config: Simulation settings.
    """

    def __init__(self, robot: Robot, config: SimConfig | None = None) -> None:
        self.robot = robot
        self.config = config or SimConfig()
        self.model, self.imap = build_mujoco_model(robot, timestep_s=self.config.timestep_s)
        self._apply_mismatch()
        self.data = mujoco.MjData(self.model)
        self.control_dt_s = self.config.timestep_s * self.config.substeps
        self.actuators = ActuatorModel(robot.limits, self.config.actuators)
        self.pushes: list[Push] = []
        torso_joint = robot.model.frames[robot.torso_frame_id].parentJoint
        self._torso_body = (
            int(self.model.jnt_bodyid[self.model.joint(robot.model.names[torso_joint]).id])
            if torso_joint > 1
            else int(self.model.jnt_bodyid[self._free_joint_id()])
        )
        self._foot_of_geom, self._corner_of_geom = _sole_corner_lookup(
            self.model.ngeom, self.imap.corner_geom_ids
        )
        self._foot_bodies = np.array(self.imap.foot_body_ids)
        # (2, 3, 1): each sole frame origin in its MuJoCo body, a column for batched matmul.
        self._sole_in_body = np.array(
            [robot.model.frames[fid].placement.translation for fid in robot.foot_frame_ids]
        )[:, :, None]
        self._q_from_qpos, self._v_from_qvel = _pin_state_gathers(self.imap)
        self._applied = np.zeros(robot.nu)
        self._contact_force6 = np.zeros((0, 6))  # grown to the most contacts seen

    def _apply_mismatch(self) -> None:
        """The simulated world's differences from the controller's model (SimConfig)."""
        cfg, model = self.config, self.model
        mass = np.full(model.nbody, cfg.mass_scale)
        mass[0] = 1.0
        names = [model.body(b).name for b in range(model.nbody)]
        for body, factor in cfg.body_mass_scale:
            if body not in names[1:]:
                raise ConfigError(
                    f"perturbation.body_mass_scale names unknown body {body!r}; the simulated "
                    f"bodies are {[n for n in names[1:] if model.body_mass[names.index(n)] > 0]}"
                )
            mass[names.index(body)] *= factor
        if np.any(mass != 1.0) or cfg.inertia_scale != 1.0:
            scale_body_masses(model, mass, np.full(model.nbody, cfg.inertia_scale))
        if cfg.friction is not None:
            geoms = [int(g) for g in self.imap.corner_geom_ids.ravel()]
            if self.imap.floor_geom_id >= 0:
                geoms.append(self.imap.floor_geom_id)
            model.geom_friction[geoms, 0] = cfg.friction

    def _free_joint_id(self) -> int:
        free = mujoco.mjtJoint.mjJNT_FREE
        return next(j for j in range(self.model.njnt) if self.model.jnt_type[j] == free)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def set_ground_height(self, height_m: float) -> None:
        """Move the floor plane to ``height_m`` now (a step under a robot in flight)."""
        if self.imap.floor_mocap_id < 0:
            raise SimulationError("this MuJoCo model was built without a floor")
        self.data.mocap_pos[self.imap.floor_mocap_id, 2] = height_m

    def add_push(self, push: Push) -> None:
        """Schedule an external force on the torso body (``xfrc_applied``)."""
        self.pushes.append(push)

    def render_frame(self) -> np.ndarray:
        """MuJoCo's ``qpos`` (what :mod:`armswing.render` draws)."""
        return self.data.qpos.copy()

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        mujoco.mj_resetData(self.model, self.data)
        v = np.zeros(self.robot.nv) if v is None else v
        qpos, qvel = mujoco_state_from_pin(self.imap, q, v, self.model.nq, self.model.nv)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        self._applied = np.zeros(self.robot.nu)
        if self.imap.floor_mocap_id >= 0:
            self.set_ground_height(self.config.ground_height_m)
        mujoco.mj_forward(self.model, self.data)
        return self.observe()

    def step(self, torques_nm: np.ndarray) -> Observation:
        d = self.data
        tau = np.asarray(torques_nm, dtype=float)
        if tau.shape != (self.robot.nu,) or not _all_finite(tau):
            raise SimulationError(
                f"torque command must be {self.robot.nu} finite values, got shape {tau.shape}"
            )
        speeds = d.qvel[self.imap.joint_dof_adr]
        self._applied = self.actuators.apply(tau, speeds)
        d.ctrl[self.imap.actuator_ids] = self._applied
        for _ in range(self.config.substeps):
            d.xfrc_applied[self._torso_body, :3] = self._push_force_n(float(d.time))
            mujoco.mj_step(self.model, d)
        if not (_all_finite(d.qpos) and _all_finite(d.qvel)):
            raise SimulationError(f"MuJoCo state diverged at t = {d.time:.4f} s")
        return self.observe()

    def _push_force_n(self, time_s: float) -> np.ndarray:
        """(3,) the sum of the pushes active at ``time_s`` [N], world axes."""
        force = np.zeros(3)
        for push in self.pushes:
            if push.active(time_s):
                force += push.force_in_world_n
        return force

    def observe(self) -> Observation:
        d = self.data
        q, v = self._pin_state()
        contacts, wrenches = self._sole_contacts_and_wrenches()
        return Observation(
            time_s=float(d.time),
            q=q,
            v=v,
            foot_wrenches_in_world=wrenches,
            corner_contacts=contacts,
            applied_torques_nm=self._applied.copy(),
        )

    def _pin_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio ``(q, v)`` of the MuJoCo state: the values of
        :func:`~armswing.robot.mujoco_model.pin_state_from_mujoco`, bit for bit, with its
        index maps gathered once (one gather per vector, then the base velocity's rotation
        into the base frame)."""
        d = self.data
        q = d.qpos[self._q_from_qpos]
        v = d.qvel[self._v_from_qvel]
        rotation_base_to_world = (
            pin.Quaternion(q[BASE_QUATERNION_Q]).normalized().toRotationMatrix()
        )
        v[BASE_LINEAR_V] = rotation_base_to_world.T @ v[BASE_LINEAR_V]
        return q, v

    def _sole_contacts_and_wrenches(self) -> tuple[np.ndarray, np.ndarray]:
        """Corner contacts (2, n_corners) and the ground wrench on each foot (2, 6).

        Each contact of a sole corner gives the force on the foot in world axes (MuJoCo's
        contact-frame force rotated by the frame's rows: normal, tangent 1, tangent 2) and
        its torque about the sole frame origin; they are summed per foot in contact order.
        The rotations are one batched product for all contacts; the rest is one compiled
        pass (:func:`accumulate_sole_wrenches`).
        """
        d = self.data
        contacts = np.zeros(self.imap.corner_geom_ids.shape, dtype=bool)
        wrenches = np.zeros((2, 6))
        n_contacts = d.ncon
        if n_contacts == 0:
            return contacts, wrenches
        con = d.contact
        accumulate_sole_wrenches(
            con.geom1,
            con.geom2,
            self._contact_forces_in_world(n_contacts, con.frame),
            con.pos,
            self._sole_origins_in_world_m(),
            self._foot_of_geom,
            self._corner_of_geom,
            contacts,
            wrenches,
        )
        return contacts, wrenches

    def _contact_forces_in_world(self, n_contacts: int, frames: np.ndarray) -> np.ndarray:
        """(n, 3) force of each contact on its geom2 in world axes (``frame.T @ f``)."""
        m, d = self.model, self.data
        if self._contact_force6.shape[0] < n_contacts:
            self._contact_force6 = np.zeros((n_contacts, 6))
        force6 = self._contact_force6
        for i in range(n_contacts):
            mujoco.mj_contactForce(m, d, i, force6[i])
        frames_t = frames.reshape(n_contacts, 3, 3).transpose(0, 2, 1)
        return np.matmul(frames_t, force6[:n_contacts, :3, None])[:, :, 0]

    def _sole_origins_in_world_m(self) -> np.ndarray:
        """(2, 3) each sole frame origin in world, from its MuJoCo body's pose."""
        d, bodies = self.data, self._foot_bodies
        rotations = d.xmat[bodies].reshape(2, 3, 3)
        return d.xpos[bodies] + np.matmul(rotations, self._sole_in_body)[:, :, 0]


def _pin_state_gathers(imap: IndexMap) -> tuple[np.ndarray, np.ndarray]:
    """(nq,) the ``qpos`` index and (nv,) the ``qvel`` index of each Pinocchio ``q`` and ``v``
    entry (:func:`~armswing.robot.mujoco_model.pin_state_from_mujoco`'s table): ``q = [p,
    quat x y z w, joints]`` from MuJoCo's ``[p, quat w x y z]``; ``v`` takes the base linear
    velocity in world axes (the caller rotates it into the base frame)."""
    a, d = imap.free_qpos_adr, imap.free_dof_adr
    q_from_qpos = np.concatenate(
        [[a, a + 1, a + 2, a + 4, a + 5, a + 6, a + 3], imap.joint_qpos_adr]
    )
    v_from_qvel = np.concatenate([np.arange(d, d + 6), imap.joint_dof_adr])
    return q_from_qpos.astype(np.intp), v_from_qvel.astype(np.intp)


def _sole_corner_lookup(n_geoms: int, corner_geom_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n_geoms,) foot and (n_geoms,) corner index of each geom: the sole corner spheres
    of ``corner_geom_ids`` (2, n_corners); -1 for every other geom."""
    foot = np.full(n_geoms, -1, dtype=np.int64)
    corner = np.full(n_geoms, -1, dtype=np.int64)
    for f, geoms in enumerate(corner_geom_ids):
        for c, g in enumerate(geoms):
            foot[int(g)], corner[int(g)] = f, c
    return foot, corner


@numba.njit(cache=True, nogil=True)
def accumulate_sole_wrenches(
    geom1: np.ndarray,
    geom2: np.ndarray,
    force_on_geom2_in_world_n: np.ndarray,
    contact_pos_in_world_m: np.ndarray,
    sole_origins_in_world_m: np.ndarray,
    foot_of_geom: np.ndarray,
    corner_of_geom: np.ndarray,
    contacts: np.ndarray,
    wrenches: np.ndarray,
) -> None:
    """Mark each sole-corner contact in ``contacts`` (2, n_corners) and add its wrench on the
    foot to ``wrenches`` (2, 6) [force; torque about the sole origin], in contact order.

    A corner that is geom1 takes minus the force on geom2 (checked first), one that is geom2
    the force itself; contacts of no sole corner are skipped. The torque is ``r x f`` with
    each component one product minus another (the arithmetic of ``numpy.cross``).
    """
    for k in range(geom1.shape[0]):
        foot = foot_of_geom[geom1[k]]
        if foot >= 0:
            corner = corner_of_geom[geom1[k]]
            sign = -1.0
        else:
            foot = foot_of_geom[geom2[k]]
            corner = corner_of_geom[geom2[k]]
            sign = 1.0
            if foot < 0:
                continue
        contacts[foot, corner] = True
        fx = sign * force_on_geom2_in_world_n[k, 0]
        fy = sign * force_on_geom2_in_world_n[k, 1]
        fz = sign * force_on_geom2_in_world_n[k, 2]
        rx = contact_pos_in_world_m[k, 0] - sole_origins_in_world_m[foot, 0]
        ry = contact_pos_in_world_m[k, 1] - sole_origins_in_world_m[foot, 1]
        rz = contact_pos_in_world_m[k, 2] - sole_origins_in_world_m[foot, 2]
        wrenches[foot, 0] += fx
        wrenches[foot, 1] += fy
        wrenches[foot, 2] += fz
        wrenches[foot, 3] += ry * fz - rz * fy
        wrenches[foot, 4] += rz * fx - rx * fz
        wrenches[foot, 5] += rx * fy - ry * fx


@numba.njit(cache=True, nogil=True)
def _all_finite(values: np.ndarray) -> bool:
    """Whether every entry of the 1-D ``values`` is finite (no NaN, no inf)."""
    return bool(np.isfinite(values).all())
