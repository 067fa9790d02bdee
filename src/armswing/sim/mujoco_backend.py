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
import numpy as np

from armswing.errors import ConfigError, SimulationError
from armswing.robot.actuator import ActuatorConfig, ActuatorModel
from armswing.robot.mujoco_model import (
    IndexMap,
    build_mujoco_model,
    mujoco_state_from_pin,
    scale_body_masses,
)
from armswing.robot.robot import Robot
from armswing.sim.backend import Backend, Observation, Push
from armswing.sim.mujoco_kernels import (
    command_to_ctrl,
    pin_state_from_qpos,
    sole_contacts_and_wrenches,
    state_finite,
)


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
        self._foot_bodies = np.array(self.imap.foot_body_ids, dtype=np.intp)
        # (2, 3): each sole frame origin in its MuJoCo body.
        self._sole_in_body = np.array(
            [robot.model.frames[fid].placement.translation for fid in robot.foot_frame_ids]
        )
        self._q_from_qpos, self._v_from_qvel = _pin_state_gathers(self.imap)
        self._nq, self._nv = robot.model.nq, robot.nv
        self._corners_shape = self.imap.corner_geom_ids.shape
        self._pyramidal = bool(self.model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL)
        # The command's path into d.ctrl (the actuator model's arrays), gathered once.
        self._nu_shape = (robot.nu,)
        self._joint_dof_adr = np.asarray(self.imap.joint_dof_adr, dtype=np.intp)
        self._actuator_ids = np.asarray(self.imap.actuator_ids, dtype=np.intp)
        self._peak_nm = self.actuators.peak_torque_nm
        self._no_load_rad_s = self.actuators.no_load_speed_rad_s
        self._slope_span_rad_s = self.actuators.slope_span_rad_s
        self._braking_full_torque = bool(self.actuators.config.braking_full_torque)
        self._applied = np.zeros(robot.nu)
        # MjData's fixed arrays (allocated with it, never moved) as views made once: each
        # attribute read makes a new view. The contact and constraint arrays live in its
        # arena, whose layout changes with every step, and are read anew.
        d = self.data
        self._qpos, self._qvel, self._ctrl = d.qpos, d.qvel, d.ctrl
        self._xpos, self._xmat = d.xpos, d.xmat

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
        return self._qpos.copy()

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        mujoco.mj_resetData(self.model, self.data)
        v = np.zeros(self.robot.nv) if v is None else v
        qpos, qvel = mujoco_state_from_pin(self.imap, q, v, self.model.nq, self.model.nv)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        self._applied[:] = 0.0
        if self.imap.floor_mocap_id >= 0:
            self.set_ground_height(self.config.ground_height_m)
        mujoco.mj_forward(self.model, self.data)
        return self.observe()

    def step(self, torques_nm: np.ndarray) -> Observation:
        d = self.data
        tau = np.asarray(torques_nm, dtype=float)
        if tau.shape != self._nu_shape or not command_to_ctrl(
            tau,
            self._qvel,
            self._joint_dof_adr,
            self._actuator_ids,
            self._peak_nm,
            self._no_load_rad_s,
            self._slope_span_rad_s,
            self._braking_full_torque,
            self._applied,
            self._ctrl,
        ):
            raise SimulationError(
                f"torque command must be {self.robot.nu} finite values, got shape {tau.shape}"
            )
        model = self.model
        if self.pushes:
            for _ in range(self.config.substeps):
                d.xfrc_applied[self._torso_body, :3] = self._push_force_n(float(d.time))
                mujoco.mj_step(model, d)
        else:  # xfrc_applied stays zero (mj_resetData's) without a push
            for _ in range(self.config.substeps):
                mujoco.mj_step(model, d)
        if not state_finite(self._qpos, self._qvel):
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
        """The observation of MuJoCo's state: Pinocchio's ``(q, v)``, bit for bit the values
        of :func:`~armswing.robot.mujoco_model.pin_state_from_mujoco` (one compiled gather
        with the base velocity's rotation, :func:`pin_state_from_qpos`), and the soles'
        contacts and wrenches (:meth:`_sole_contacts_and_wrenches`)."""
        d = self.data
        q, v = np.empty(self._nq), np.empty(self._nv)
        pin_state_from_qpos(self._qpos, self._qvel, self._q_from_qpos, self._v_from_qvel, q, v)
        contacts, wrenches, feet = self._sole_contacts_and_wrenches()
        return Observation(
            time_s=d.time,
            q=q,
            v=v,
            foot_wrenches_in_world=wrenches,
            corner_contacts=contacts,
            applied_torques_nm=self._applied.copy(),
            feet_in_contact=(bool(feet[0]), bool(feet[1])),
        )

    def _sole_contacts_and_wrenches(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Corner contacts (2, n_corners), the ground wrench on each foot (2, 6) and whether
        each foot (left, right) has a corner in contact (2,).

        Each contact of a sole corner gives the force on the foot in world axes (MuJoCo's
        contact-frame force, ``mj_contactForce``'s, rotated by the frame's rows: normal,
        tangent 1, tangent 2) and its torque about the sole frame origin; they are summed
        per foot in contact order, in one compiled pass over MuJoCo's contact arrays
        (:func:`~armswing.sim.mujoco_kernels.sole_contacts_and_wrenches`).
        """
        d = self.data
        contacts = np.zeros(self._corners_shape, dtype=bool)
        wrenches = np.zeros((2, 6))
        feet = np.zeros(2, dtype=bool)
        if d.ncon == 0:
            return contacts, wrenches, feet
        con = d.contact
        sole_contacts_and_wrenches(
            con.geom1,
            con.geom2,
            con.frame,
            con.pos,
            con.efc_address,
            con.dim,
            con.friction,
            d.efc_force,
            self._pyramidal,
            self._xpos,
            self._xmat,
            self._foot_bodies,
            self._sole_in_body,
            self._foot_of_geom,
            self._corner_of_geom,
            contacts,
            wrenches,
            feet,
        )
        return contacts, wrenches, feet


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
