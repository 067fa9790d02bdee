"""The interface every jump planner sits behind: a target in, a plan that yields the phase
references out.

The run loop (:mod:`armswing.experiment.run`), the series (:mod:`armswing.experiment.series`)
and run.json read a plan only through :class:`JumpPlan`; they never learn which planner made
it. A plan lives in its own frame: the sagittal x forward, z up, the stance feet's midpoint
at ``stance_foot_in_world_m`` on the ground at the start of the push-off. The run places it
where the robot really is (:mod:`armswing.experiment.phase_references`).

What a plan yields per phase, at a plan time ``t`` (the phase's own time span clipped):

- push-off and landing (:class:`StanceSample`): the CoM (position, velocity, acceleration),
  the arms' pitch momentum and its rate (the F-SLIP flywheel, eq. 3: ``I thetad`` and
  ``tau``), the arms' swing angle (``theta``, the swing joints' turn), the legs' extension
  between crouch (0) and full extension (1);
- flight (:class:`FlightSample`): the ballistic CoM and both soles from the CoM.

Optional fields are what a whole-body plan gives beyond the F-SLIP model (all joints as a
posture reference, the full centroidal momentum and its rate, the contact forces per foot);
the F-SLIP plan leaves them None. Arrays are 3-vectors (x, y, z) in the plan's frame; a
sagittal plan has y = 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from armswing.fslip.params import PlannerSettings
from armswing.robot.robot import Robot
from armswing.wbc import PointReference


@dataclass(frozen=True)
class PlanTarget:
    """What a planner is asked for.

    Attributes:
        robot: The robot (its model, limits and postures).
        height_m: Motion height h: CoM apex above its standing height [m].
        distance_m: Motion distance d: CoM travel from the initial to the final rest [m].
        arm_swing: AS (the arms free) or NAS (the arms held at their posture).
        settings: The planner's settings (durations, knots, limits' fractions); None: the
            defaults.
        highest: The highest jump the planner finds at ``distance_m`` instead of a jump to
            ``height_m`` (not used then); the plan's ``height_m`` is its apex.
    """

    robot: Robot
    height_m: float
    distance_m: float
    arm_swing: bool = True
    settings: PlannerSettings | None = None
    highest: bool = False


@dataclass(frozen=True)
class WholeBodyExtras:
    """What a whole-body plan adds to a sample (each None when the plan does not give it).

    Attributes:
        posture_rad: (nu,) every joint's planned position: the posture reference.
        joint_velocity_rad_s: (nu,) every joint's planned velocity.
        centroidal_momentum: (6,) linear [kg m/s] then angular [N m s] centroidal momentum.
        centroidal_momentum_rate: (6,) its rate [N, N m].
        contact_forces_n: per foot, its planned contact force(s) in world axes [N] (an
            array of shape (3,) or (corners, 3)).
    """

    posture_rad: np.ndarray | None = None
    joint_velocity_rad_s: np.ndarray | None = None
    centroidal_momentum: np.ndarray | None = None
    centroidal_momentum_rate: np.ndarray | None = None
    contact_forces_n: tuple[np.ndarray, ...] | None = None


NO_EXTRAS = WholeBodyExtras()
"""A sample without whole-body extras (the F-SLIP plan's)."""


@dataclass(frozen=True)
class StanceSample:
    """A stance phase (push-off or landing) of a plan at one time, in the plan's frame.

    Attributes:
        com: The CoM: position [m], velocity [m/s], acceleration [m/s^2]; the acceleration
            is zero past the phase's end (the reference holds the end state).
        pitch_momentum_nms: The arms' planned pitch momentum (eq. 3: ``I thetad``) [N m s].
        pitch_momentum_rate_nm: Its planned rate (the flywheel torque tau) [N m].
        swing_angle_rad: The arms' swing angle theta: the swing joints' turn from their
            posture (eq. 3) [rad].
        leg_extension: The legs between the crouch (0) and full extension (1), for the
            joint posture between those postures.
        extras: The whole-body extras (:class:`WholeBodyExtras`).
    """

    com: PointReference
    pitch_momentum_nms: float
    pitch_momentum_rate_nm: float
    swing_angle_rad: float
    leg_extension: float
    extras: WholeBodyExtras = NO_EXTRAS


@dataclass(frozen=True)
class FlightSample:
    """The flight of a plan at one time, in the plan's frame.

    Attributes:
        com: The ballistic CoM (acceleration -g).
        feet_from_com: (left, right) sole minus CoM: position, velocity, acceleration (a
            sagittal plan: y = 0, the run adds each foot's lateral offset).
        extras: The whole-body extras.
    """

    com: PointReference
    feet_from_com: tuple[PointReference, PointReference]
    extras: WholeBodyExtras = NO_EXTRAS


@runtime_checkable
class JumpPlan(Protocol):
    """A planned jump: push-off from the crouch, flight, landing to rest (times from the
    push-off's start [s])."""

    @property
    def planner(self) -> str:
        """The name of the planner that made it (a key of the planners' registry)."""
        ...

    @property
    def height_m(self) -> float: ...

    @property
    def distance_m(self) -> float: ...

    @property
    def arm_swing(self) -> bool: ...

    @property
    def takeoff_s(self) -> float: ...

    @property
    def touchdown_s(self) -> float: ...

    @property
    def end_s(self) -> float:
        """When the landing reaches rest."""
        ...

    @property
    def gravity_m_s2(self) -> float: ...

    @property
    def leg_length_standing_m(self) -> float:
        """The robot's leg length standing (the WBC's gains are scaled to it)."""
        ...

    @property
    def crouch_com_in_world_m(self) -> np.ndarray:
        """(x, z) the CoM at the start of the push-off (the crouch the run moves to)."""
        ...

    @property
    def stance_foot_in_world_m(self) -> np.ndarray:
        """(x, z) the soles' midpoint in the push-off."""
        ...

    @property
    def landing_foot_in_world_m(self) -> np.ndarray:
        """(x, z) the soles' midpoint after the touch-down."""
        ...

    @property
    def takeoff_velocity_in_world_m_s(self) -> np.ndarray:
        """(xd, zd) the CoM velocity at take-off."""
        ...

    @property
    def iterations(self) -> Mapping[str, int]:
        """The solver's iterations per phase it solved."""
        ...

    def push_off(self, t_s: float) -> StanceSample:
        """The push-off at plan time ``t_s`` (clipped to ``[0, takeoff_s]``)."""
        ...

    def flight(self, t_s: float) -> FlightSample:
        """The flight at plan time ``t_s`` (the CoM ballistic at any time, the feet
        clipped to ``[takeoff_s, touchdown_s]``)."""
        ...

    def landing(self, t_s: float) -> StanceSample:
        """The landing at plan time ``t_s`` (clipped to ``[touchdown_s, end_s]``; past the
        end, the pitch momentum's rate is 0)."""
        ...

    def to_json(self) -> dict[str, Any]:
        """The plan as run.json's ``plan`` record (and its ``plan.json``)."""
        ...

    def save(self, path: str | Path) -> Path:
        """Write the plan's file (``plan.json``)."""
        ...

    def plot(self, path: str | Path) -> Path:
        """Draw the plan's trajectories (``plan.png``)."""
        ...

    def summary(self) -> str:
        """One line that says what was planned (``armswing plan`` prints it)."""
        ...


class SeriesPlanner(Protocol):
    """The plans of a jump series: the first jump from rest, then each rebound from a
    touch-down (:mod:`armswing.experiment.series`)."""

    @property
    def rebound_duration_s(self) -> float:
        """The longest rebound stance [s] (the series' log is sized with it)."""
        ...

    def first(self, height_m: float, distance_m: float) -> JumpPlan:
        """The first jump, from the crouched rest, its landing ``d`` ahead of its feet."""
        ...

    def rebound(
        self,
        touchdown_state: np.ndarray,
        height_m: float,
        distance_m: float,
        warm_start: JumpPlan | None = None,
    ) -> JumpPlan:
        """The next jump from a touch-down state ``(x, z, xd, zd, theta, thetad)`` (x from
        the new stance's feet, z above the ground)."""
        ...


class Planner(Protocol):
    """A jump planner: a target in, a :class:`JumpPlan` out."""

    @property
    def name(self) -> str: ...

    @property
    def plans_series(self) -> bool:
        """Whether it plans jump series (:meth:`series`)."""
        ...

    def plan(self, target: PlanTarget) -> JumpPlan: ...

    def series(self, target: PlanTarget) -> SeriesPlanner:
        """The planner of a series of ``target.robot``, ``target.arm_swing`` and settings
        (its height and distance: the first jump's)."""
        ...


__all__ = [
    "NO_EXTRAS",
    "FlightSample",
    "JumpPlan",
    "PlanTarget",
    "Planner",
    "SeriesPlanner",
    "StanceSample",
    "WholeBodyExtras",
]
