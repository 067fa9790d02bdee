"""The F-SLIP planner (paper sec. III, eqs. 1-16) behind the planners' interface.

:class:`FslipJumpPlan` wraps an :class:`armswing.fslip.plan.Plan` (its ``fslip``) as a
:class:`~armswing.planning.interface.JumpPlan`; :class:`FslipPlanner` plans one through
:func:`armswing.fslip.planner.plan_jump`, and a series through
:class:`~armswing.fslip.planner.JumpPlanner`'s rebounds.

The samplers run once per control tick, so they sample the plan at their one time: a stance
in one compiled pass over its knot arrays (:func:`~armswing.planning.stance_sampling.sample_stance`,
the arithmetic of :meth:`~armswing.fslip.plan.StanceTrajectory.sample_at` in its order),
the flight with :meth:`~armswing.fslip.flight.FlightPhase.foot_from_com_at` on Python
floats: the same arithmetic in the same order as the whole-array samples, so the same bits.

- Stance CoM (push-off, landing): the plan's (x, z) at the (clipped) time; past the phase's
  end the acceleration is zero (the reference holds the end state).
- Flight CoM: ballistic from the take-off state (docs/paper-notes.md, "Past the planned
  take-off"): ``x0 + vx s``, ``z0 + vz s - g s^2 / 2``.
- Feet in flight: each sole at ``foot_plan - com_plan`` from the CoM (the leg of length r at
  angle beta, eqs. 12-13); velocity and acceleration are central finite differences over
  :data:`FINITE_DIFFERENCE_S` (the flight leg angle is piecewise linear in time).
- Arms: the flywheel (eq. 3): angle theta, momentum ``I thetad``, rate tau.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from armswing.errors import InfeasibleJumpError
from armswing.fslip.flight import FlightPhase
from armswing.fslip.params import FslipParams, fslip_params_from_robot
from armswing.fslip.plan import Plan
from armswing.fslip.planner import JumpPlanner, JumpTarget, plan_jump
from armswing.planning.interface import FlightSample, JumpPlan, PlanTarget, StanceSample
from armswing.planning.stance_sampling import sample_stance, stance_knots
from armswing.wbc import PointReference

FINITE_DIFFERENCE_S = 1e-3
NAME = "fslip"


def ballistic_com(flight: FlightPhase, t_plan_s: float) -> PointReference:
    """The flight's ballistic CoM at plan time ``t_plan_s`` (any time: past the planned
    take-off with the feet still down, the push-off stops pushing)."""
    s = t_plan_s - flight.start_s
    g = flight.gravity_m_s2
    x0, z0 = flight.takeoff_com_in_world_m
    vx, vz = flight.takeoff_com_velocity_in_world_m_s
    return PointReference(
        position_m=np.array([x0 + vx * s, 0.0, z0 + vz * s - 0.5 * g * s * s]),
        velocity_m_s=np.array([vx, 0.0, vz - g * s]),
        acceleration_m_s2=np.array([0.0, 0.0, -g]),
    )


def _flight_foot_from_com(plan: Plan, t_plan_s: float) -> tuple[float, float]:
    t = min(max(t_plan_s, plan.takeoff_s), plan.touchdown_s)  # np.clip, NaN kept
    return plan.flight.foot_from_com_at(t)


def flight_foot_from_com_m(plan: Plan, t_plan_s: float) -> np.ndarray:
    """(2,) planned foot minus CoM (x, z) in flight at plan time ``t_plan_s`` (clipped)."""
    return np.array(_flight_foot_from_com(plan, t_plan_s))


def flight_feet_from_com(plan: Plan, t_plan_s: float) -> tuple[PointReference, PointReference]:
    """Both soles from the CoM in flight (eqs. 24-26), y = 0: the planned leg; each foot its
    own arrays."""
    h = FINITE_DIFFERENCE_S
    before_x, before_z = _flight_foot_from_com(plan, t_plan_s - h)
    now_x, now_z = _flight_foot_from_com(plan, t_plan_s)
    after_x, after_z = _flight_foot_from_com(plan, t_plan_s + h)
    vel_x = (after_x - before_x) / (2 * h)
    vel_z = (after_z - before_z) / (2 * h)
    acc_x = (after_x - 2 * now_x + before_x) / (h * h)
    acc_z = (after_z - 2 * now_z + before_z) / (h * h)
    return tuple(  # type: ignore[return-value]
        PointReference(
            np.array([now_x, 0.0, now_z]),
            np.array([vel_x, 0.0, vel_z]),
            np.array([acc_x, 0.0, acc_z]),
        )
        for _ in range(2)
    )


@dataclass(frozen=True)
class FslipJumpPlan:
    """An F-SLIP :class:`~armswing.fslip.plan.Plan` as a
    :class:`~armswing.planning.interface.JumpPlan` (see the module docstring)."""

    fslip: Plan

    planner = NAME

    # ------------------------------------------------------------- the plan's numbers
    @property
    def params(self) -> FslipParams:
        return self.fslip.params

    @property
    def height_m(self) -> float:
        return self.fslip.height_m

    @property
    def distance_m(self) -> float:
        return self.fslip.distance_m

    @property
    def arm_swing(self) -> bool:
        return self.fslip.arm_swing

    @property
    def takeoff_s(self) -> float:
        return self.fslip.takeoff_s

    @property
    def touchdown_s(self) -> float:
        return self.fslip.touchdown_s

    @property
    def end_s(self) -> float:
        return self.fslip.duration_s

    @property
    def gravity_m_s2(self) -> float:
        return self.fslip.params.gravity_m_s2

    @property
    def leg_length_standing_m(self) -> float:
        return self.fslip.params.leg_length_standing_m

    @property
    def crouch_com_in_world_m(self) -> np.ndarray:
        return self.fslip.jumping.com_position_in_world_m[0].copy()

    @property
    def stance_foot_in_world_m(self) -> np.ndarray:
        return self.fslip.stance_foot_in_world_m

    @property
    def landing_foot_in_world_m(self) -> np.ndarray:
        return self.fslip.landing_foot_in_world_m

    @property
    def takeoff_velocity_in_world_m_s(self) -> np.ndarray:
        return self.fslip.takeoff_velocity_in_world_m_s

    @property
    def iterations(self) -> Mapping[str, int]:
        return {k: v["iterations"] for k, v in self.fslip.solver.items() if isinstance(v, dict)}

    # ---------------------------------------------------------------- the samplers
    @cached_property
    def _stance_knots(self) -> dict[str, Any]:
        """Each stance phase's knot arrays for :func:`sample_stance` (a StructRef of
        :class:`~armswing.planning.stance_sampling.StanceKnots`, built on first use)."""
        p = self.fslip.params
        return {
            phase: stance_knots(
                stance, p.flywheel_inertia_kg_m2, p.leg_length_crouch_m, p.leg_length_extended_m
            )
            for phase, stance in (("jumping", self.fslip.jumping), ("landing", self.fslip.landing))
        }

    @cached_property
    def _stance_ends(self) -> dict[str, float]:
        """Each stance phase's last knot time [s], and its samples past it, each made once
        (:meth:`_stance`)."""
        return {"jumping": self.fslip.jumping.end_s, "landing": self.fslip.landing.end_s}

    @cached_property
    def _held_samples(self) -> dict[tuple[str, bool], StanceSample]:
        return {}

    def _stance(self, phase: str, t_s: float, torque_past_end: bool) -> StanceSample:
        t_s = float(t_s)
        if t_s > self._stance_ends[phase]:
            # Past the end the sample is the end's, whatever the time (sample_stance clips
            # it and holds the acceleration at zero): one sample, made once.
            held = self._held_samples.get((phase, torque_past_end))
            if held is None:
                held = self._held_samples[(phase, torque_past_end)] = self._sampled(
                    phase, t_s, torque_past_end
                )
            return held
        return self._sampled(phase, t_s, torque_past_end)

    def _sampled(self, phase: str, t_s: float, torque_past_end: bool) -> StanceSample:
        com, momentum, torque, angle, extension = sample_stance(
            self._stance_knots[phase], t_s, torque_past_end
        )
        return StanceSample(
            com=PointReference(com[0], com[1], com[2]),
            pitch_momentum_nms=momentum,
            pitch_momentum_rate_nm=torque,
            swing_angle_rad=angle,
            leg_extension=extension,
        )

    def push_off(self, t_s: float) -> StanceSample:
        return self._stance("jumping", t_s, torque_past_end=True)

    def flight(self, t_s: float) -> FlightSample:
        return FlightSample(
            com=ballistic_com(self.fslip.flight, t_s),
            feet_from_com=flight_feet_from_com(self.fslip, t_s),
        )

    def landing(self, t_s: float) -> StanceSample:
        return self._stance("landing", t_s, torque_past_end=False)

    # ---------------------------------------------------------------------- files
    def to_json(self) -> dict[str, Any]:
        return self.fslip.to_json()

    def save(self, path: str | Path) -> Path:
        return self.fslip.save(path)

    def plot(self, path: str | Path) -> Path:
        from armswing.fslip.plot import plot_plan

        return plot_plan(self.fslip, path)

    def summary(self) -> str:
        plan = self.fslip
        vx, vz = plan.takeoff_velocity_in_world_m_s
        beta = math.degrees(plan.flight.landing_leg_angle_rad)
        return (
            f"planned {'AS' if plan.arm_swing else 'NAS'} jump h = {plan.height_m:g} m, "
            f"d = {plan.distance_m:g} m: take-off velocity ({vx:.4f}, {vz:.4f}) m/s at "
            f"t = {plan.takeoff_s:.3f} s, flight {plan.flight.duration_s:.3f} s, landing angle "
            f"{beta:.2f} deg, rest at t = {plan.duration_s:.3f} s, cost (eq. 11) {plan.cost:.5f}"
        )


def as_jump_plan(plan: JumpPlan | Plan) -> JumpPlan:
    """``plan`` as a :class:`~armswing.planning.interface.JumpPlan` (an F-SLIP
    :class:`~armswing.fslip.plan.Plan` wrapped)."""
    return FslipJumpPlan(plan) if isinstance(plan, Plan) else plan


class FslipSeriesPlanner:
    """A jump series with F-SLIP rebounds (:meth:`~armswing.fslip.planner.JumpPlanner.plan_rebound`)."""

    def __init__(self, target: PlanTarget) -> None:
        self.arm_swing = target.arm_swing
        self.planner = JumpPlanner(fslip_params_from_robot(target.robot), target.settings)

    @property
    def rebound_duration_s(self) -> float:
        return self.planner.settings.rebound_duration_s

    def first(self, height_m: float, distance_m: float) -> JumpPlan:
        """The first jump; the rebound's solvers are built after it, so no replan pays
        for them."""
        plan = self.planner.plan_series_start(
            JumpTarget(height_m, distance_m), arm_swing=self.arm_swing
        )
        self.planner.build_rebound()
        return FslipJumpPlan(plan)

    def rebound(
        self,
        touchdown_state: np.ndarray,
        height_m: float,
        distance_m: float,
        warm_start: JumpPlan | None = None,
    ) -> JumpPlan:
        warm = warm_start.fslip if isinstance(warm_start, FslipJumpPlan) else None
        plan = self.planner.plan_rebound(
            touchdown_state,
            JumpTarget(height_m, distance_m),
            arm_swing=self.arm_swing,
            warm_start=warm,
        )
        return FslipJumpPlan(plan)


class FslipPlanner:
    """The F-SLIP planner (eqs. 1-16): the flywheel free for AS, locked for NAS."""

    name = NAME
    plans_series = True

    def plan(self, target: PlanTarget) -> JumpPlan:
        params = fslip_params_from_robot(target.robot)
        if target.highest:
            highest = JumpPlanner(params, target.settings).highest_plan(
                target.distance_m, target.arm_swing
            )
            if highest is None:
                raise InfeasibleJumpError(
                    f"no F-SLIP jump at distance {target.distance_m:g} m "
                    f"({'AS' if target.arm_swing else 'NAS'}, {target.robot.config.name}) "
                    "within the limits, not even 1 mm high"
                )
            return FslipJumpPlan(highest)
        return FslipJumpPlan(
            plan_jump(
                params,
                target.height_m,
                target.distance_m,
                arm_swing=target.arm_swing,
                settings=target.settings,
            )
        )

    def series(self, target: PlanTarget) -> FslipSeriesPlanner:
        return FslipSeriesPlanner(target)


__all__ = [
    "FINITE_DIFFERENCE_S",
    "FslipJumpPlan",
    "FslipPlanner",
    "FslipSeriesPlanner",
    "as_jump_plan",
    "ballistic_com",
    "flight_feet_from_com",
    "flight_foot_from_com_m",
]
