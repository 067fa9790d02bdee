"""Per-phase whole-body controllers: standing, jumping, flight and landing (paper sec. IV).

Each controller is the QP of :class:`~armswing.wbc.qp.WholeBodyQp` with the tasks the paper
lists for its phase, plus low-weight regularisation (posture; the arm hold when arm swing is
off):

=========  ==============================================  ===========================
phase      tasks (paper)                                   costs
=========  ==============================================  ===========================
standing   CoM (17-19) + torso level (32-34)               not in the paper
jumping    CoM (17-19) + pitch momentum rate (20-21)       (22), (23)
flight     foot trajectory (24-26) + foot level (27-29)    (30), (31), both feet
landing    CoM (17-19) + torso level (32-34)               (35), (36)
=========  ==============================================  ===========================

Usage::

    controller = JumpingController(robot)            # or Standing/Flight/LandingController
    state = RobotState(robot).update(q, v)           # once per tick
    solution = controller.compute(state, References(com=PointReference(p, v, a)),
                                  contacts=(True, True))
    tau = solution.torques_nm                        # (nu,), in robot.joint_names order

The contact set is an input of every call (the jump run switches it from the simulated
contacts); an empty set (flight) is a regular case. A failed solve never raises: the
controller retries cold, then holds its previous torques with joint damping, and records an
:class:`ControllerEvent` in :attr:`PhaseController.events` (and the ``armswing.wbc`` logger).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot
from armswing.wbc.config import WbcConfig
from armswing.wbc.contacts import ContactSet
from armswing.wbc.qp import QpProblem, WbcSolution, WholeBodyQp
from armswing.wbc.state import RobotState
from armswing.wbc.tasks import (
    ArmHoldTask,
    CentroidalPitchMomentumTask,
    ComTask,
    FootLevelTask,
    FootTask,
    PostureTask,
    Task,
    TorsoLevelTask,
)

LOG = logging.getLogger("armswing.wbc")
HOLD_DAMPING_NM_S = 2.0  # joint damping [N m s/rad] of the hold fallback
BOTH_FEET: ContactSet = (True, True)
NO_FEET: ContactSet = (False, False)


@dataclass(frozen=True)
class PointReference:
    """A reference trajectory sample of a point: position [m], velocity [m/s], acceleration [m/s^2]."""

    position_m: np.ndarray
    velocity_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acceleration_m_s2: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class References:
    """References of one tick; a field left None keeps the controller's previous (or hold) value.

    Attributes:
        com: CoM in world (jumping, landing, standing).
        feet: (left, right) sole positions from the CoM, world axes (flight).
        foot_rotations_to_world: (left, right) sole orientations (flight); default level.
        torso_rotation_to_world: Torso orientation (standing, landing); default level.
        pitch_momentum_rate_nm: Planned flywheel torque (eq. 3), used by the jumping
            controller only with ``WbcConfig.track_planned_momentum_rate``.
        pitch_momentum_nms: Planned flywheel momentum, idem.
        posture_rad: (nu,) joint reference of the posture and arm-hold tasks.
    """

    com: PointReference | None = None
    feet: tuple[PointReference, PointReference] | None = None
    foot_rotations_to_world: tuple[np.ndarray, np.ndarray] | None = None
    torso_rotation_to_world: np.ndarray | None = None
    pitch_momentum_rate_nm: float = 0.0
    pitch_momentum_nms: float = 0.0
    posture_rad: np.ndarray | None = None


@dataclass(frozen=True)
class ControllerEvent:
    """Something the controller did that a log should show (e.g. a QP fallback)."""

    tick: int
    phase: str
    kind: str
    message: str


class PhaseController:
    """Base of the per-phase controllers: tasks + :class:`WholeBodyQp` + fallback.

    Args:
        robot: The robot.
        config: Weights and gains (default :class:`WbcConfig`).
        arm_swing: If False the arm joints are held at the posture reference (the paper's NAS).
        solver: QP solver name (``"daqp"`` or ``"proxsuite"``).
        actuators: Actuator model for the torque limits (default from ``robot.limits``).
        check_residuals: Store the constraint residuals in every solution (for tests).

    Attributes:
        last_problem: The full QP of the last tick, built on request (see the property).
        last_solution: The solution of the last tick (its own arrays).
    """

    phase = "base"
    _regularise_torso = False  # phases whose paper tasks leave the torso attitude free

    def __init__(
        self,
        robot: Robot,
        config: WbcConfig | None = None,
        arm_swing: bool = True,
        solver: str = "daqp",
        actuators: ActuatorModel | None = None,
        check_residuals: bool = False,
    ) -> None:
        self.robot = robot
        self.config = config or WbcConfig()
        self.arm_swing = arm_swing
        self.qp = WholeBodyQp(robot, self.config, solver=solver, actuators=actuators)
        self.check_residuals = check_residuals
        self.posture = PostureTask(self.config.posture, robot.nv)
        self.posture.set_reference(robot.posture("standing")[7:])
        self.arm_hold = ArmHoldTask(self.config.arm_hold, robot.nv, robot.arm_mask)
        self.arm_hold.set_reference(robot.posture("standing")[7:])
        self.tasks: list[Task] = self._phase_tasks()
        self.tasks.append(self.posture)
        if self._regularise_torso and self.config.torso_regularisation.weight > 0.0:
            self.torso_regularisation = TorsoLevelTask(
                self.config.torso_regularisation, robot.torso_frame_id
            )
            self.tasks.append(self.torso_regularisation)
        if not arm_swing:
            self.tasks.append(self.arm_hold)
        self.events: list[ControllerEvent] = []
        self._last_tick: tuple[RobotState, ContactSet] | None = None
        self.last_solution: WbcSolution | None = None
        self._tick = 0
        self._initialised = False

    def _phase_tasks(self) -> list[Task]:
        return []

    def reset(self) -> None:
        """Forget the hold references, warm starts and the previous torques."""
        self._initialised = False
        self.last_solution = None
        for contacts in list(self.qp._solvers):
            self.qp.solver_for(contacts).reset()

    def _hold_references(self, state: RobotState) -> None:
        """First tick: references that keep the robot where it is (overridden by References)."""

    def _apply_references(self, state: RobotState, references: References) -> None:
        if references.posture_rad is not None:
            self.posture.set_reference(references.posture_rad)
            self.arm_hold.set_reference(references.posture_rad)

    def compute(
        self,
        state: RobotState,
        references: References | None = None,
        contacts: ContactSet = BOTH_FEET,
    ) -> WbcSolution:
        """One control tick: references -> QP -> torques.

        Args:
            state: This tick's robot state (updated at the measured ``(q, v)``).
            references: References of this tick (None: hold).
            contacts: Feet in contact (left, right).

        Returns:
            The solution: torques [N m] (nu,), qdd, corner forces [N], status.
        """
        if not self._initialised:
            self._hold_references(state)
            self._initialised = True
        self._apply_references(state, references or References())
        contacts = tuple(map(bool, contacts))
        self._last_tick = (state, contacts)
        result, solution = self.qp.solve_tick(state, self.tasks, contacts)
        if solution is None:
            self._event("qp_failed", f"{result.status}; retrying without warm start")
            result, solution = self.qp.solve_tick(state, self.tasks, contacts, cold=True)
            if solution is not None:
                solution.status = "fallback_cold_start"
        if solution is None:
            self._event("qp_failed", f"{result.status}; holding previous torques with damping")
            solution = self._hold(state, contacts, result.status)
        if self.check_residuals:
            problem = self.last_problem
            assert problem is not None
            solution.residuals = self.qp.residuals(problem, solution)
        self.last_solution = solution
        self._tick += 1
        return solution

    @property
    def last_problem(self) -> QpProblem | None:
        """The full QP of the last tick (None before one), built on request.

        Built from the last tick's state object and contacts, so it describes the last tick
        as long as that state has not been updated since (what tests and logs need: the
        controller itself solves without it, see :meth:`WholeBodyQp.solve_tick`).
        """
        if self._last_tick is None:
            return None
        state, contacts = self._last_tick
        return self.qp.build(state, self.tasks, contacts)

    def _hold(self, state: RobotState, contacts: ContactSet, status: str) -> WbcSolution:
        """Fallback: previous torques minus joint damping, within the actuator bounds."""
        previous = (
            self.last_solution.torques_nm
            if self.last_solution is not None
            else np.zeros(self.robot.nu)
        )
        tau = previous - HOLD_DAMPING_NM_S * state.joint_velocities_rad_s
        lower, upper = self.qp.torque_limits.bounds_nm(state)
        tau = np.clip(tau, lower, upper)
        return WbcSolution(
            qdd=np.zeros(self.robot.nv),
            forces_in_world_n=np.zeros(
                (sum(contacts) * self.robot.config.corners_in_foot_m.shape[0], 3)
            ),
            torques_nm=tau,
            contacts=contacts,
            status="fallback_hold",
            solver_status=status,
        )

    def _event(self, kind: str, message: str) -> None:
        event = ControllerEvent(self._tick, self.phase, kind, message)
        self.events.append(event)
        LOG.warning("wbc %s tick %d: %s: %s", self.phase, self._tick, kind, message)


class _ComControllerMixin(PhaseController):
    com: ComTask

    def _hold_references(self, state: RobotState) -> None:
        self.com.set_reference(state.com_position_in_world_m)

    def _apply_references(self, state: RobotState, references: References) -> None:
        super()._apply_references(state, references)
        if references.com is not None:
            r = references.com
            self.com.set_reference(r.position_m, r.velocity_m_s, r.acceleration_m_s2)


class StandingController(_ComControllerMixin):
    """Standing balance: CoM + torso level (+ posture), feet in contact."""

    phase = "standing"

    def _phase_tasks(self) -> list[Task]:
        self.com = ComTask(self.config.com)
        self.torso = TorsoLevelTask(self.config.torso_level, self.robot.torso_frame_id)
        return [self.com, self.torso]

    def _apply_references(self, state: RobotState, references: References) -> None:
        super()._apply_references(state, references)
        if references.torso_rotation_to_world is not None:
            self.torso.set_reference(references.torso_rotation_to_world)


class LandingController(StandingController):
    """Landing phase (costs 35-36): CoM tracking + torso level (+ posture)."""

    phase = "landing"


class JumpingController(_ComControllerMixin):
    """Jumping phase (costs 22-23): CoM tracking + pitch momentum rate (+ posture).

    The pitch momentum rate reference is 0 (eq. 21, the paper) unless
    ``WbcConfig.track_planned_momentum_rate``: then it is
    ``References.pitch_momentum_rate_nm`` (the planned flywheel torque of eq. 3).
    """

    phase = "jumping"
    _regularise_torso = True

    def _phase_tasks(self) -> list[Task]:
        self.com = ComTask(self.config.com)
        self.pitch_momentum = CentroidalPitchMomentumTask(self.config.pitch_momentum)
        return [self.com, self.pitch_momentum]

    def _apply_references(self, state: RobotState, references: References) -> None:
        super()._apply_references(state, references)
        if self.config.track_planned_momentum_rate:
            self.pitch_momentum.set_reference(
                references.pitch_momentum_rate_nm, references.pitch_momentum_nms
            )
        else:
            self.pitch_momentum.set_reference(0.0, 0.0)


class FlightController(PhaseController):
    """Flight phase (costs 30-31): both feet track trajectories from the CoM and stay level."""

    phase = "flight"
    _regularise_torso = True

    def _phase_tasks(self) -> list[Task]:
        self.feet = tuple(
            FootTask(self.config.foot, fid, relative_to_com=True)
            for fid in self.robot.foot_frame_ids
        )
        self.foot_levels = tuple(
            FootLevelTask(self.config.foot_level, fid) for fid in self.robot.foot_frame_ids
        )
        return [*self.feet, *self.foot_levels]

    def _hold_references(self, state: RobotState) -> None:
        for task in self.feet:
            task.set_reference(task.value(state))

    def _apply_references(self, state: RobotState, references: References) -> None:
        super()._apply_references(state, references)
        if references.feet is not None:
            for task, r in zip(self.feet, references.feet, strict=True):
                task.set_reference(r.position_m, r.velocity_m_s, r.acceleration_m_s2)
        if references.foot_rotations_to_world is not None:
            for level, R in zip(self.foot_levels, references.foot_rotations_to_world, strict=True):
                level.set_reference(R)
