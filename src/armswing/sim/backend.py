"""The simulation interface: a backend with ``reset``, ``step`` and ``observe``.

Controllers only see :class:`Observation` (Pinocchio-convention state, contacts) and send
joint torques, so they run the same against MuJoCo (:class:`~armswing.sim.mujoco_backend.
MujocoBackend`) and against the physics-free :class:`~armswing.sim.mock_backend.MockBackend`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from armswing.robot.actuator import ActuatorModel


@dataclass(frozen=True)
class Observation:
    """What the controller reads each tick.

    Attributes:
        time_s: Simulation time [s].
        q: Configuration (nq,), Pinocchio convention (:mod:`armswing.robot.robot`).
        v: Generalised velocity (nv,), Pinocchio convention.
        foot_wrenches_in_world: (2, 6) ground reaction on each foot (left, right):
            [force (N), torque about the sole frame origin (N m)], world axes.
        corner_contacts: (2, n_corners) True where a sole corner touches the ground.
        applied_torques_nm: (nu,) torques the motors gave (after the actuator model).
        feet_in_contact: Whether each foot (left, right) has a corner in contact, when the
            backend gives it (then it must agree with ``corner_contacts``); None: computed
            from ``corner_contacts`` by :attr:`foot_contacts`.
    """

    time_s: float
    q: np.ndarray
    v: np.ndarray
    foot_wrenches_in_world: np.ndarray
    corner_contacts: np.ndarray
    applied_torques_nm: np.ndarray
    feet_in_contact: tuple[bool, bool] | None = None

    @property
    def foot_contacts(self) -> tuple[bool, bool]:
        """Whether each foot (left, right) has at least one corner in contact."""
        if self.feet_in_contact is not None:
            return self.feet_in_contact
        contacts = np.asarray(self.corner_contacts, dtype=bool)
        return bool(contacts[0].any()), bool(contacts[1].any())


@dataclass(frozen=True)
class Push:
    """A constant external force on the torso body over a time window.

    Attributes:
        force_in_world_n: (3,) force [N] applied at the torso body's centre of mass.
        start_s: Start time [s].
        duration_s: Duration [s]; the impulse is ``force * duration`` [N s].
    """

    force_in_world_n: np.ndarray
    start_s: float
    duration_s: float

    def active(self, time_s: float) -> bool:
        return self.start_s <= time_s < self.start_s + self.duration_s


class Backend(ABC):
    """A simulator of the robot, stepped at the control period with torques held in between.

    Attributes:
        control_dt_s: The control period [s].
        actuators: The actuator model between the command and the joint (what a command
            becomes at given joint speeds).
    """

    control_dt_s: float
    actuators: ActuatorModel

    @property
    @abstractmethod
    def time_s(self) -> float:
        """Current simulation time [s]."""

    @abstractmethod
    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        """Put the robot at ``(q, v)`` (Pinocchio convention), time 0."""

    @abstractmethod
    def step(self, torques_nm: np.ndarray) -> Observation:
        """Apply joint torques (nu,) for one control period; returns the new observation."""

    @abstractmethod
    def observe(self) -> Observation:
        """The observation of the current state."""

    @abstractmethod
    def add_push(self, push: Push) -> None:
        """Schedule an external force on the torso body."""

    @abstractmethod
    def set_ground_height(self, height_m: float) -> None:
        """Move the floor to ``height_m`` now (a step under a robot in flight)."""

    @abstractmethod
    def render_frame(self) -> np.ndarray:
        """What a renderer of this backend needs to draw the current instant (a copy)."""
