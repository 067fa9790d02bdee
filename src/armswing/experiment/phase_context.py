"""What a phase's references, contacts and exit checks read and write
(:data:`armswing.experiment.phases.PHASES`): the run's context, its loop's memory and the
actions a run offers the events.

:class:`PhaseContext` is the plan and where the run placed it (the push-off's and the
landing's offsets, the times the phases began), the robot's postures and states, and the
contact flags of the stance in progress. :class:`LoopState` is what the loop carries from
tick to tick (the log, the switches, the take-off's debounce, the rest's dwell).
:class:`RunActions` is what an event may do to the run (a push, the floor's step, the
series' hooks).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple, Protocol

import numpy as np

from armswing.experiment.config import JumpConfig
from armswing.experiment.log import LogWriter
from armswing.planning import JumpPlan
from armswing.robot.robot import Robot
from armswing.wbc import PointReference, References, RobotState
from armswing.wbc.profiles import ControllerProfile


class TickReferences(NamedTuple):
    """A tick's references, and the logged planned flywheel angle [rad] and momentum [N m s]."""

    references: References
    flywheel_angle_rad: float = 0.0
    flywheel_momentum_nms: float = 0.0


@dataclass(frozen=True)
class Postures:
    """The robot's joint postures the references blend between, and its swing joints.

    Attributes:
        standing_rad, crouch_rad, extended_rad: (nu,) the named postures' joints.
        swing_mask: (nu,) the swing joints (eq. 3).
        swing_sign: +1 when a positive swing-joint turn gives positive pitch momentum.
    """

    standing_rad: np.ndarray
    crouch_rad: np.ndarray
    extended_rad: np.ndarray
    swing_mask: np.ndarray
    swing_sign: float


@dataclass
class PhaseContext:
    """The run's context of its phases (see the module docstring).

    Attributes:
        config, robot, profile: The run's config, robot and controller profile.
        plan: The plan tracked (a series' current jump's).
        state: The true state (the log, the end conditions).
        control_state: The controller's view of it (noisy when the run has noise).
        postures: The postures the references use.
        t_jump_s: When the push-off's plan started [s].
        t_takeoff_s, t_touchdown_s: When the flight and the landing began [s].
        flight_time_scale: The planned flight's duration over the one the take-off's
            measured CoM predicts (:meth:`begin_flight`); 1 for a plan without every joint.
        jump_offset_m, landing_offset_m: (2,) (dx, dz) the measured feet's midpoint minus
            the plan's, at the push-off's and at the landing's start.
        com_y_m: The lateral CoM position held [m].
        feet_y_from_com_m: (left, right) the soles' lateral offsets from the CoM [m].
        hold_com, crouch_com_m, standing_com_m: The CoM held standing, the crouch's CoM
            (plan placed at the feet), the CoM at the reset.
        planted: Whether this push-off's feet are planted (a rebound's plant once both
            touch).
        feet_released: Whether this push-off's QP has released the feet.
        feet_down: Whether both feet have been down together in this landing.
        rebound: Whether the push-off in progress is a series' rebound (the arms follow
            the plan's flywheel).
    """

    config: JumpConfig
    robot: Robot
    profile: ControllerProfile
    plan: JumpPlan
    state: RobotState
    control_state: RobotState
    postures: Postures
    t_jump_s: float
    t_takeoff_s: float = math.nan
    t_touchdown_s: float = math.nan
    flight_time_scale: float = 1.0
    jump_offset_m: np.ndarray = field(default_factory=lambda: np.zeros(2))
    landing_offset_m: np.ndarray = field(default_factory=lambda: np.zeros(2))
    com_y_m: float = 0.0
    feet_y_from_com_m: tuple[float, float] = (0.0, 0.0)
    hold_com: PointReference = field(default_factory=lambda: PointReference(np.zeros(3)))
    crouch_com_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    standing_com_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    planted: bool = True
    feet_released: bool = False
    feet_down: bool = False
    rebound: bool = False
    _held: dict[str, tuple[tuple[object, ...], TickReferences]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def foot_midpoint_xz(self) -> np.ndarray:
        """(x, z) the soles' midpoint, as the controller sees it."""
        left, right = (
            self.control_state.frame_placement_in_world(f).translation
            for f in self.robot.foot_frame_ids
        )
        mid = 0.5 * (left + right)
        return np.array([mid[0], mid[2]])

    def held(
        self, name: str, inputs: tuple[object, ...], build: Callable[[], TickReferences]
    ) -> TickReferences:
        """The references ``build`` makes from ``inputs``, made once while every input is
        the same object as at the last call for ``name`` (a phase whose references stop
        changing: the standing hold, the crouch's held end, the landing past its plan's
        end). The context's inputs are replaced when they change, never written in place,
        so the same objects give the same references."""
        entry = self._held.get(name)
        if entry is not None and all(map(operator.is_, entry[0], inputs)):
            return entry[1]
        references = build()
        self._held[name] = (inputs, references)
        return references

    def start(self) -> None:
        """Where the references start, from the state at the reset: the CoM held standing,
        the plan placed at the feet, the feet's lateral offsets from the CoM."""
        cstate = self.control_state
        self.standing_com_m = self.state.com_position_in_world_m.copy()
        self.hold_com = PointReference(cstate.com_position_in_world_m.copy())
        self.com_y_m = float(self.hold_com.position_m[1])
        self.jump_offset_m = self.foot_midpoint_xz() - self.plan.stance_foot_in_world_m
        plan_start = self.plan.crouch_com_in_world_m
        self.crouch_com_m = np.array(
            [
                plan_start[0] + self.jump_offset_m[0],
                self.com_y_m,
                plan_start[1] + self.jump_offset_m[1],
            ]
        )
        soles_y = [
            cstate.frame_placement_in_world(f).translation[1] for f in self.robot.foot_frame_ids
        ]
        self.feet_y_from_com_m = (soles_y[0] - self.com_y_m, soles_y[1] - self.com_y_m)
        # A plan that gives every joint starts its push-off from its own crouch posture.
        plan_crouch = self.plan.push_off(0.0).extras.posture_rad
        if plan_crouch is not None:
            self.postures = replace(self.postures, crouch_rad=np.array(plan_crouch))
        self.t_takeoff_s = math.nan
        self.t_touchdown_s = math.nan
        self.landing_offset_m = np.zeros(2)

    def begin_push_off(self, t_s: float, rebound: bool = False) -> None:
        """A (rebound) push-off's plan starts now, placed where the feet are; a rebound's
        feet are planted once both touch."""
        self.t_jump_s = t_s
        if rebound:
            self.jump_offset_m = self.foot_midpoint_xz() - self.plan.stance_foot_in_world_m
        self.planted = not rebound
        self.rebound = rebound

    def begin_flight(self, event_s: float, t_s: float) -> None:
        """The flight began at ``event_s`` (seen at ``t_s``). A plan that gives every joint
        is re-timed to the flight the measured CoM predicts: its feet are where the plan
        has them at touch-down when the robot gets there, even after a lower or higher
        take-off than planned. The ballistic CoM from its height ``z`` and rate ``vz`` at
        ``t_s`` reaches the plan's touch-down height ``z_td`` (placed at the feet) after
        ``tau = (vz + sqrt(vz^2 + 2 g (z - z_td))) / g``; the scale is ``T_plan /
        (t_s - event_s + tau)``."""
        self.t_takeoff_s = event_s
        self.flight_time_scale = 1.0
        plan = self.plan
        if plan.push_off(0.0).extras.posture_rad is None:
            return
        g = plan.gravity_m_s2
        planned_s = plan.touchdown_s - plan.takeoff_s
        z_td = plan.flight(plan.touchdown_s).com.position_m[2] + self.jump_offset_m[1]
        z = float(self.control_state.com_position_in_world_m[2])
        vz = float(self.control_state.com_velocity_in_world_m_s[2])
        disc = vz * vz + 2.0 * g * (z - z_td)
        if planned_s <= 0.0 or disc < 0.0:
            return
        predicted_s = (t_s - event_s) + (vz + math.sqrt(disc)) / g
        if predicted_s > 0.0:
            self.flight_time_scale = planned_s / predicted_s

    def begin_landing(self, t_s: float) -> None:
        """The landing's plan starts now, placed where the feet are."""
        self.t_touchdown_s = t_s
        self.feet_down = False  # until both feet are down together
        self.landing_offset_m = self.foot_midpoint_xz() - self.plan.landing_foot_in_world_m


@dataclass
class LoopState:
    """What one run's loop carries from tick to tick: the log and its records, and what
    the phase machine's checks remember (the take-off's debounce, the rest's dwell)."""

    log: LogWriter
    capacity: int  # rows the log holds: the run stops at the last
    time_limit_s: float  # the run stops after this simulated time [s]
    switches: dict[str, float | None]  # run.json's phase_switch_times_s
    events: list[dict[str, Any]] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    residual_rows: list[dict[str, float] | None] = field(default_factory=list)
    tick: int = 0
    phase_label: str = "stand"  # the log's phase of the latest row
    airborne_since_s: float | None = None  # the take-off's debounce: first airborne tick
    airborne_row: int = 0  # and its row
    rest_since_s: float | None = None  # the rest's dwell: first still tick
    apex_seen: bool = False
    touched_down: bool = False
    fall: dict[str, Any] | None = None

    @property
    def end_reason(self) -> str:
        """How the run ended: ``fell``, else ``rest`` once at rest, else ``timeout``."""
        if self.fall is not None:
            return "fell"
        return "rest" if self.switches["rest"] is not None else "timeout"


class RunActions(Protocol):
    """What an event's action may do to the run (:class:`~armswing.experiment.run.JumpRun`)."""

    @property
    def ctx(self) -> PhaseContext: ...

    def schedule_push(self, event_s: float, now_s: float, events: list[dict[str, Any]]) -> None:
        """The configured push, its offset after the event at ``event_s``."""
        ...

    def set_ground_height(self, height_m: float) -> None:
        """The floor moves to ``height_m`` (a landing step)."""
        ...

    def on_takeoff(self, t_s: float, events: list[dict[str, Any]]) -> None:
        """The run's hook at each take-off (a series replans)."""
        ...

    def on_touchdown(self, t_s: float, events: list[dict[str, Any]]) -> str:
        """The run's hook at each touch-down: the phase that follows."""
        ...


__all__ = ["LoopState", "PhaseContext", "Postures", "RunActions", "TickReferences"]
