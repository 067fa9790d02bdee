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
    build_mujoco_model,
    mujoco_state_from_pin,
    pin_state_from_mujoco,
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
        corner_ids = self.imap.corner_geom_ids
        self._corner_of_geom = {
            int(g): (f, c) for f in range(2) for c, g in enumerate(corner_ids[f])
        }
        self._sole_in_body = [
            np.array(robot.model.frames[fid].placement.translation) for fid in robot.foot_frame_ids
        ]
        self._applied = np.zeros(robot.nu)
        self._force6 = np.zeros(6)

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
        if tau.shape != (self.robot.nu,) or not np.all(np.isfinite(tau)):
            raise SimulationError(
                f"torque command must be {self.robot.nu} finite values, got shape {tau.shape}"
            )
        speeds = d.qvel[self.imap.joint_dof_adr]
        self._applied = self.actuators.apply(tau, speeds)
        d.ctrl[self.imap.actuator_ids] = self._applied
        for _ in range(self.config.substeps):
            force = np.zeros(3)
            for push in self.pushes:
                if push.active(float(d.time)):
                    force += push.force_in_world_n
            d.xfrc_applied[self._torso_body, :3] = force
            mujoco.mj_step(self.model, d)
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise SimulationError(f"MuJoCo state diverged at t = {d.time:.4f} s")
        return self.observe()

    def observe(self) -> Observation:
        m, d = self.model, self.data
        q, v = pin_state_from_mujoco(self.imap, d.qpos, d.qvel)
        n_c = self.imap.corner_geom_ids.shape[1]
        contacts = np.zeros((2, n_c), dtype=bool)
        wrenches = np.zeros((2, 6))
        soles = [
            d.xpos[b] + d.xmat[b].reshape(3, 3) @ s
            for b, s in zip(self.imap.foot_body_ids, self._sole_in_body, strict=True)
        ]
        for i in range(d.ncon):
            con = d.contact[i]
            g1, g2 = int(con.geom1), int(con.geom2)
            if g1 in self._corner_of_geom:
                foot, corner = self._corner_of_geom[g1]
                sign = -1.0  # the force is on geom2; the foot is geom1
            elif g2 in self._corner_of_geom:
                foot, corner = self._corner_of_geom[g2]
                sign = 1.0
            else:
                continue
            contacts[foot, corner] = True
            mujoco.mj_contactForce(m, d, i, self._force6)
            frame = con.frame.reshape(3, 3)  # rows: normal, tangent 1, tangent 2 (world)
            force = sign * (frame.T @ self._force6[:3])
            wrenches[foot, :3] += force
            wrenches[foot, 3:] += np.cross(con.pos - soles[foot], force)
        return Observation(
            time_s=float(d.time),
            q=q,
            v=v,
            foot_wrenches_in_world=wrenches,
            corner_contacts=contacts,
            applied_torques_nm=self._applied.copy(),
        )
