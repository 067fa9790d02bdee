"""A backend without physics, for controller tests that do not need a simulator."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import JOINTS_V
from armswing.robot.robot import Robot
from armswing.sim.backend import Backend, Observation, Push


class MockBackend(Backend):
    """Integrates the state kinematically at constant velocity; records the commands.

    No dynamics: ``q <- integrate(q, v dt)``, ``v`` unchanged (or as set by :meth:`reset`).
    The foot contacts are whatever :attr:`foot_contacts` says (default both): a pair, or a
    function of the time giving the pair (a scripted jump: both feet off the ground between
    a take-off and a touch-down time), with zero wrenches. The torque commands go through the actuator model and are kept in
    :attr:`commands`.
    """

    def __init__(
        self,
        robot: Robot,
        control_dt_s: float = 0.001,
        foot_contacts: tuple[bool, bool] | Callable[[float], tuple[bool, bool]] = (True, True),
    ) -> None:
        self.robot = robot
        self.control_dt_s = control_dt_s
        self.foot_contacts = foot_contacts
        self.actuators = ActuatorModel(robot.limits)
        self.commands: list[np.ndarray] = []
        self._q = robot.posture("standing")
        self._v = np.zeros(robot.nv)
        self._time_s = 0.0
        self._applied = np.zeros(robot.nu)
        self.pushes: list[Push] = []
        self.ground_height_m = 0.0

    @property
    def time_s(self) -> float:
        return self._time_s

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        self._q = np.array(q, dtype=float)
        self._v = np.zeros(self.robot.nv) if v is None else np.array(v, dtype=float)
        self._time_s = 0.0
        self.commands.clear()
        return self.observe()

    def step(self, torques_nm: np.ndarray) -> Observation:
        self._applied = self.actuators.apply(np.asarray(torques_nm), self._v[JOINTS_V])
        self.commands.append(self._applied.copy())
        self._q = pin.integrate(self.robot.model, self._q, self._v * self.control_dt_s)
        self._time_s += self.control_dt_s
        return self.observe()

    def add_push(self, push: Push) -> None:
        """Recorded in :attr:`pushes` (no physics acts on it)."""
        self.pushes.append(push)

    def set_ground_height(self, height_m: float) -> None:
        self.ground_height_m = height_m

    def render_frame(self) -> np.ndarray:
        """The configuration ``q`` (Pinocchio convention)."""
        return self._q.copy()

    def observe(self) -> Observation:
        n_c = self.robot.config.corners_in_foot_m.shape[0]
        feet = (
            self.foot_contacts(self._time_s) if callable(self.foot_contacts) else self.foot_contacts
        )
        contacts = np.repeat(np.asarray(feet, dtype=bool)[:, None], n_c, axis=1)
        return Observation(
            time_s=self._time_s,
            q=self._q.copy(),
            v=self._v.copy(),
            foot_wrenches_in_world=np.zeros((2, 6)),
            corner_contacts=contacts,
            applied_torques_nm=self._applied.copy(),
        )
