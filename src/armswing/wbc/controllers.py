"""Per-phase whole-body controllers: standing, jumping, flight and landing (paper sec. IV).

Every phase controller is one :class:`PhaseController`: the QP of
:class:`~armswing.wbc.qp.WholeBodyQp` with the tasks its :class:`~armswing.wbc.profiles.PhaseWbc`
lists (a profile's phase, :mod:`armswing.wbc.profiles`):

=========  ==============================================  ===========================
phase      the paper's tasks                               costs
=========  ==============================================  ===========================
standing   CoM (17-19) + torso level (32-34) + posture     not in the paper
jumping    CoM (17-19) + pitch momentum rate (20-21)       (22), (23)
flight     foot trajectory (24-26) + foot level (27-29)    (30), (31), both feet
landing    CoM (17-19) + torso level (32-34)               (35), (36)
=========  ==============================================  ===========================

plus, in the ``armswing`` profile, its switched extras. Without arm swing (NAS) the arm
joints are held by an equality of the QP (:class:`~armswing.wbc.constraints.JointHoldConstraint`),
not by a task, in every phase.

Usage::

    controller = JumpingController(robot)            # or Standing/Flight/LandingController
    controller = PhaseController(robot, ControllerProfile.named("paper").phase("jumping"))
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

from armswing.errors import ConfigError
from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import JOINTS_Q
from armswing.robot.robot import Robot
from armswing.wbc.config import WbcConfig
from armswing.wbc.contacts import ContactSet
from armswing.wbc.profiles import TASK_NAMES, ControllerProfile, PhaseWbc
from armswing.wbc.qp import QpProblem, WbcSolution, WholeBodyQp
from armswing.wbc.state import RobotState
from armswing.wbc.tasks import (
    CentroidalPitchMomentumTask,
    ComTask,
    FootLevelTask,
    FootTask,
    PostureTask,
    Task,
    TorsoLevelTask,
    TorsoPitchBoundTask,
)
from armswing.wbc.tasks.trajectory import CentroidalAngularMomentumTask, JointTrajectoryTask

LOG = logging.getLogger("armswing.wbc")
HOLD_DAMPING_NM_S = 2.0  # joint damping [N m s/rad] of the hold fallback
BOTH_FEET: ContactSet = (True, True)
NO_FEET: ContactSet = (False, False)
CONTACT_SETS: tuple[ContactSet, ...] = (BOTH_FEET, (True, False), (False, True), NO_FEET)
"""Every contact set of a biped: a controller builds a compiled table for each when it is made,
so that no tick builds one (a take-off's release, a one-foot landing switch sets)."""
RELEASED = "released"
"""Status of a solution whose feet were released because none kept them planted."""
SOLVED_STATUSES = ("optimal", RELEASED)
"""Statuses of a tick solved by the QP (anything else is a fallback)."""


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
        pitch_momentum_rate_nm: Planned flywheel torque (eq. 3), used by a pitch-momentum
            task only when its phase tracks the planned flywheel
            (``PhaseWbc.track_planned_flywheel``).
        pitch_momentum_nms: Planned flywheel momentum, idem.
        posture_rad: (nu,) joint reference of the posture task (and of the joint
            trajectory task).
        joint_velocity_rad_s: (nu,) the joints' planned velocity (joint trajectory task).
        joint_acceleration_rad_s2: (nu,) their planned acceleration (idem).
        angular_momentum_nms: (3,) planned centroidal angular momentum (angular momentum
            task; a whole-body plan's).
        angular_momentum_rate_nm: (3,) its planned rate (idem).
    """

    com: PointReference | None = None
    feet: tuple[PointReference, PointReference] | None = None
    foot_rotations_to_world: tuple[np.ndarray, np.ndarray] | None = None
    torso_rotation_to_world: np.ndarray | None = None
    pitch_momentum_rate_nm: float = 0.0
    pitch_momentum_nms: float = 0.0
    posture_rad: np.ndarray | None = None
    joint_velocity_rad_s: np.ndarray | None = None
    joint_acceleration_rad_s2: np.ndarray | None = None
    angular_momentum_nms: np.ndarray | None = None
    angular_momentum_rate_nm: np.ndarray | None = None


@dataclass(frozen=True)
class ControllerEvent:
    """Something the controller did that a log should show (e.g. a QP fallback)."""

    tick: int
    phase: str
    kind: str
    message: str


class PhaseController:
    """One phase's controller: the tasks of a :class:`PhaseWbc` + :class:`WholeBodyQp` + fallback.

    Args:
        robot: The robot.
        phase_wbc: The phase's task list, weights and gains.
        arm_swing: If False the arm joints are held by :class:`JointHoldConstraint` at the
            standing posture's angles (the paper's NAS: the arms do not swing).
        solver: QP solver name (``"daqp"`` or ``"proxsuite"``).
        actuators: Actuator model for the torque limits (default from ``robot.limits``).
        check_residuals: Store the constraint residuals in every solution (for tests).

    Attributes:
        tasks: The QP's tasks, in the order of ``phase_wbc.tasks`` (feet: left, right).
        task_names: One name per task (``"feet"`` and ``"foot_level"`` appear per foot).
        last_problem: The full QP of the last tick, built on request (see the property).
        last_solution: The solution of the last tick (its own arrays).
    """

    phase = "base"

    def __init__(
        self,
        robot: Robot,
        phase_wbc: PhaseWbc,
        arm_swing: bool = True,
        solver: str = "daqp",
        actuators: ActuatorModel | None = None,
        check_residuals: bool = False,
    ) -> None:
        self.robot = robot
        self.phase_wbc = phase_wbc
        self.phase = phase_wbc.phase
        self.config = config = phase_wbc.config
        self.arm_swing = arm_swing
        held = np.zeros(robot.nu, dtype=bool) if arm_swing else robot.arm_mask
        self.qp = WholeBodyQp(robot, config, solver=solver, actuators=actuators, held_joints=held)
        self.qp.joint_hold.set_reference(robot.posture("standing")[JOINTS_Q])
        self.check_residuals = check_residuals
        self.com: ComTask | None = None
        self.pitch_momentum: CentroidalPitchMomentumTask | None = None
        self.feet: tuple[FootTask, ...] = ()
        self.foot_levels: tuple[FootLevelTask, ...] = ()
        self.torso: TorsoLevelTask | None = None
        self.torso_bound: TorsoPitchBoundTask | None = None
        self.posture: PostureTask | None = None
        self.angular_momentum: CentroidalAngularMomentumTask | None = None
        self.joint_trajectory: JointTrajectoryTask | None = None
        self.tasks: list[Task] = []
        self.task_names: list[str] = []
        for name in phase_wbc.tasks:
            for task in self._make_task(name):
                self.tasks.append(task)
                self.task_names.append(name)
        if self.posture is not None:
            self.posture.set_reference(robot.posture("standing")[JOINTS_Q])
        if self.joint_trajectory is not None:
            self.joint_trajectory.set_reference(robot.posture("standing")[JOINTS_Q])
        self.events: list[ControllerEvent] = []
        self._last_tick: tuple[RobotState, ContactSet] | None = None
        self.last_solution: WbcSolution | None = None
        self._tick = 0
        self._initialised = False
        self.build_tables()

    def build_tables(self) -> None:
        """Build the compiled tick's table of every contact set (:data:`CONTACT_SETS`) now,
        before any tick (about 0.3 ms each): made at the first tick of a phase, a table
        would delay that tick. The constructor calls it; call it again after
        :meth:`WholeBodyQp.clear_tables`."""
        for contacts in CONTACT_SETS:
            self.qp.task_table(self.tasks, contacts)

    def _make_task(self, name: str) -> list[Task]:
        """The task(s) of one name of :data:`~armswing.wbc.profiles.TASK_NAMES`."""
        robot, cfg = self.robot, self.config
        if name == "com":
            self.com = ComTask(cfg.com)
            return [self.com]
        if name == "pitch_momentum":
            self.pitch_momentum = CentroidalPitchMomentumTask(cfg.pitch_momentum)
            return [self.pitch_momentum]
        if name == "feet":
            self.feet = tuple(
                FootTask(cfg.foot, fid, relative_to_com=True) for fid in robot.foot_frame_ids
            )
            return list(self.feet)
        if name == "foot_level":
            self.foot_levels = tuple(FootLevelTask(cfg.foot_level, f) for f in robot.foot_frame_ids)
            return list(self.foot_levels)
        if name == "torso_level":
            self.torso = TorsoLevelTask(cfg.torso_level, robot.torso_frame_id)
            return [self.torso]
        if name == "posture":
            self.posture = PostureTask(cfg.posture, robot.nv)
            return [self.posture]
        if name == "torso_bound":
            self.torso_bound = TorsoPitchBoundTask(cfg.torso_bound, robot.torso_frame_id)
            return [self.torso_bound]
        if name == "angular_momentum":
            self.angular_momentum = CentroidalAngularMomentumTask(cfg.angular_momentum)
            return [self.angular_momentum]
        if name == "joint_trajectory":
            every_joint = np.ones(robot.nu, dtype=bool)
            self.joint_trajectory = JointTrajectoryTask(cfg.joint_trajectory, robot.nv, every_joint)
            return [self.joint_trajectory]
        raise ConfigError(f"unknown task {name!r}: expected one of {TASK_NAMES}")

    def reset(self) -> None:
        """Forget the hold references, warm starts and the previous torques."""
        self._initialised = False
        self.last_solution = None
        for contacts in list(self.qp._solvers):
            self.qp.solver_for(contacts).reset()

    def hold_references(self, state: RobotState) -> None:
        """First tick: references that keep the robot where it is (overridden by References)."""
        if self.com is not None:
            self.com.set_reference(state.com_position_in_world_m)
        for task in self.feet:
            task.set_reference(task.value(state))

    def _apply_references(self, state: RobotState, references: References) -> None:
        """Write this tick's references into the tasks that use them."""
        if references.posture_rad is not None and self.posture is not None:
            self.posture.set_reference(references.posture_rad)
        if references.com is not None and self.com is not None:
            r = references.com
            self.com.set_reference(r.position_m, r.velocity_m_s, r.acceleration_m_s2)
        if self.pitch_momentum is not None:
            if self.phase_wbc.track_planned_flywheel:
                self.pitch_momentum.set_reference(
                    references.pitch_momentum_rate_nm, references.pitch_momentum_nms
                )
            else:
                self.pitch_momentum.set_reference(0.0, 0.0)
        if references.feet is not None:
            for task, r in zip(self.feet, references.feet, strict=True):
                task.set_reference(r.position_m, r.velocity_m_s, r.acceleration_m_s2)
        if references.foot_rotations_to_world is not None:
            for level, R in zip(self.foot_levels, references.foot_rotations_to_world, strict=True):
                level.set_reference(R)
        if references.torso_rotation_to_world is not None and self.torso is not None:
            self.torso.set_reference(references.torso_rotation_to_world)
        if self.angular_momentum is not None:
            rate, momentum = references.angular_momentum_rate_nm, references.angular_momentum_nms
            self.angular_momentum.set_reference(
                np.zeros(3) if rate is None else rate,
                np.zeros(3) if momentum is None else momentum,
            )
        if references.posture_rad is not None and self.joint_trajectory is not None:
            self.joint_trajectory.set_reference(
                references.posture_rad,
                references.joint_velocity_rad_s,
                references.joint_acceleration_rad_s2,
            )

    def compute(
        self,
        state: RobotState,
        references: References | None = None,
        contacts: ContactSet = BOTH_FEET,
        release_if_infeasible: bool = False,
    ) -> WbcSolution:
        """One control tick: references -> QP -> torques.

        Args:
            state: This tick's robot state (updated at the measured ``(q, v)``).
            references: References of this tick (None: hold).
            contacts: Feet in contact (left, right).
            release_if_infeasible: When no solution keeps ``contacts`` planted (the QP is
                infeasible, also from a cold start), solve with no foot held instead: the
                feet are leaving the ground (the end of a push-off). The solution's status
                is then ``"released"`` and its ``contacts`` the empty set.

        Returns:
            The solution: torques [N m] (nu,), qdd, corner forces [N], status.
        """
        if not self._initialised:
            self.hold_references(state)
            self._initialised = True
        self._apply_references(state, references or References())
        if self.torso_bound is not None:
            self.torso_bound.update(state)
        contacts = tuple(map(bool, contacts))
        self._last_tick = (state, contacts)
        result, solution = self.qp.solve_tick(state, self.tasks, contacts)
        # An infeasible stance stays infeasible from a cold start: when the feet may be
        # released, they are at once.
        releasing = release_if_infeasible and any(contacts) and result.infeasible
        if solution is None and not releasing:
            self._event("qp_failed", f"{result.status}; retrying without warm start")
            result, solution = self.qp.solve_tick(state, self.tasks, contacts, cold=True)
            if solution is not None:
                solution.status = "fallback_cold_start"
        if solution is None and release_if_infeasible and any(contacts):
            self._event(
                "contacts_released",
                f"{result.status} with {contacts}; feet released",
                logging.INFO,  # the take-off itself, not a fault
            )
            result, solution = self.qp.solve_tick(state, self.tasks, NO_FEET)
            if solution is not None:
                solution.status = RELEASED
                contacts = NO_FEET
                self._last_tick = (state, contacts)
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

    def _event(self, kind: str, message: str, level: int = logging.WARNING) -> None:
        event = ControllerEvent(self._tick, self.phase, kind, message)
        self.events.append(event)
        LOG.log(level, "wbc %s tick %d: %s: %s", self.phase, self._tick, kind, message)


class _ProfileController(PhaseController):
    """A phase of a profile as a controller class (default: the ``armswing`` profile).

    Args:
        robot: The robot.
        config: Weights and gains before the phase's own settings (default :class:`WbcConfig`).
        arm_swing, solver, actuators, check_residuals: As :class:`PhaseController`.
        profile: The controller profile (default: ``ControllerProfile()``, ``armswing``).
    """

    profile_phase = "stand"

    def __init__(
        self,
        robot: Robot,
        config: WbcConfig | None = None,
        arm_swing: bool = True,
        solver: str = "daqp",
        actuators: ActuatorModel | None = None,
        check_residuals: bool = False,
        profile: ControllerProfile | None = None,
    ) -> None:
        phase_wbc = (profile or ControllerProfile()).phase(self.profile_phase, config)
        super().__init__(robot, phase_wbc, arm_swing, solver, actuators, check_residuals)


class StandingController(_ProfileController):
    """Standing balance (not in the paper): CoM + torso level + posture, feet down."""

    profile_phase = "stand"


class JumpingController(_ProfileController):
    """Jumping phase (costs 22-23): CoM + pitch momentum rate (+ the profile's extras)."""

    profile_phase = "jumping"


class FlightController(_ProfileController):
    """Flight phase (costs 30-31): both feet from the CoM, kept level (+ extras)."""

    profile_phase = "flight"


class LandingController(_ProfileController):
    """Landing phase (costs 35-36): CoM + torso level (+ extras)."""

    profile_phase = "landing"
