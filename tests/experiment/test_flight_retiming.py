"""A whole-body plan's flight is re-timed to the flight the take-off's measured CoM predicts
(:meth:`armswing.experiment.phase_context.PhaseContext.begin_flight`), so that the feet
reach the plan's touch-down configuration when the ballistic CoM reaches the plan's
touch-down height; a plan without every joint (the F-SLIP plan's) keeps its own clock.

A toy ballistic plan: take-off at ``T0`` from height ``Z0`` at ``VZ`` (and ``VX``), touch-down
back at ``Z_TD``, the soles moving relative to the CoM at a constant velocity, so that the
feet's reference is a known function of the plan's time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from armswing.experiment.phase_context import PhaseContext
from armswing.experiment.phase_references import flight_references
from armswing.planning import FlightSample
from armswing.planning.interface import NO_EXTRAS, StanceSample, WholeBodyExtras
from armswing.wbc import PointReference

G = 9.81
T0, Z0, VX, VZ, Z_TD = 0.3, 0.74, 0.2, 1.6, 0.70
FOOT_VELOCITY = np.array([0.5, 0.0, 1.2])  # the soles relative to the CoM [m/s]
FLIGHT_S = (VZ + math.sqrt(VZ * VZ + 2.0 * G * (Z0 - Z_TD))) / G
POSTURE = np.zeros(4)


@dataclass(frozen=True)
class BallisticPlan:
    """Push-off, flight and landing of a toy plan; ``whole_body``: its samples give every
    joint (the extras of a whole-body plan), else none (as the F-SLIP plan's)."""

    whole_body: bool = True
    gravity_m_s2: float = G
    takeoff_s: float = T0
    touchdown_s: float = T0 + FLIGHT_S

    def _extras(self, t_s: float) -> WholeBodyExtras:
        if not self.whole_body:
            return NO_EXTRAS
        return WholeBodyExtras(
            posture_rad=POSTURE + t_s,
            joint_velocity_rad_s=np.ones(4),
            centroidal_momentum=np.zeros(6),
        )

    def push_off(self, t_s: float) -> StanceSample:
        com = PointReference(np.array([0.0, 0.0, Z0]))
        return StanceSample(com, 0.0, 0.0, 0.0, 0.0, extras=self._extras(t_s))

    def flight(self, t_s: float) -> FlightSample:
        s = t_s - T0
        com = PointReference(
            np.array([VX * s, 0.0, Z0 + VZ * s - 0.5 * G * s * s]),
            np.array([VX, 0.0, VZ - G * s]),
            np.array([0.0, 0.0, -G]),
        )
        clipped = min(max(s, 0.0), FLIGHT_S)
        foot = PointReference(
            np.array([-0.1, 0.0, -0.6]) + FOOT_VELOCITY * clipped, FOOT_VELOCITY, np.zeros(3)
        )
        return FlightSample(com, (foot, foot), self._extras(t_s))


def _context(plan: BallisticPlan, z_m: float, vz_m_s: float) -> PhaseContext:
    """A run's context at take-off, the CoM measured at (z, vz); the feet placed at 0."""
    state = SimpleNamespace(
        com_position_in_world_m=np.array([0.0, 0.0, z_m]),
        com_velocity_in_world_m_s=np.array([VX, 0.0, vz_m_s]),
    )
    none: Any = None
    return PhaseContext(
        config=none,
        robot=none,
        profile=none,
        plan=plan,  # type: ignore[arg-type]
        state=state,  # type: ignore[arg-type]
        control_state=state,  # type: ignore[arg-type]
        postures=SimpleNamespace(extended_rad=POSTURE),  # type: ignore[arg-type]
        t_jump_s=1.0,
    )


def test_a_take_off_as_planned_keeps_the_plans_clock() -> None:
    ctx = _context(BallisticPlan(), Z0, VZ)
    ctx.begin_flight(2.0, 2.0)
    assert ctx.flight_time_scale == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("vz_m_s", [1.2, 1.9])
def test_the_feet_reach_touch_down_when_the_measured_com_does(vz_m_s: float) -> None:
    """A slower (faster) take-off: the ballistic CoM from (Z0, vz) reaches Z_TD after
    ``tau = (vz + sqrt(vz^2 + 2 g (Z0 - Z_TD))) / g``; the feet's reference is the plan's
    touch-down feet then, and its velocity the plan's times ``FLIGHT_S / tau``; seen a few
    ticks after the take-off's first airborne tick, the elapsed time counts."""
    plan = BallisticPlan()
    event_s, seen_s = 2.0, 2.004
    z_seen = Z0 + vz_m_s * (seen_s - event_s) - 0.5 * G * (seen_s - event_s) ** 2
    vz_seen = vz_m_s - G * (seen_s - event_s)
    ctx = _context(plan, z_seen, vz_seen)
    ctx.begin_flight(event_s, seen_s)
    tau = (vz_m_s + math.sqrt(vz_m_s**2 + 2.0 * G * (Z0 - Z_TD))) / G
    assert ctx.flight_time_scale == pytest.approx(FLIGHT_S / tau, rel=1e-9)
    refs = flight_references(ctx, event_s + tau).references
    assert refs.feet is not None
    planned = plan.flight(plan.touchdown_s).feet_from_com[0]
    np.testing.assert_allclose(refs.feet[0].position_m, planned.position_m, atol=1e-12)
    np.testing.assert_allclose(refs.feet[0].velocity_m_s, FOOT_VELOCITY * FLIGHT_S / tau)
    assert refs.joint_velocity_rad_s is not None
    np.testing.assert_allclose(refs.joint_velocity_rad_s, np.full(4, FLIGHT_S / tau))


def test_a_plan_without_every_joint_keeps_its_clock() -> None:
    ctx = _context(BallisticPlan(whole_body=False), Z0, 0.5 * VZ)
    ctx.begin_flight(2.0, 2.0)
    assert ctx.flight_time_scale == 1.0
    refs = flight_references(ctx, 2.0 + 0.1).references
    assert refs.feet is not None
    expected = BallisticPlan().flight(T0 + 0.1).feet_from_com[0]
    np.testing.assert_allclose(refs.feet[0].position_m, expected.position_m)
    np.testing.assert_allclose(refs.feet[0].velocity_m_s, expected.velocity_m_s)
