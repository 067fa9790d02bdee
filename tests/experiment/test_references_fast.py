"""The per-tick reference builders equal their whole-array forms bit for bit.

The tick's path: the F-SLIP plan behind the planners' interface
(:class:`armswing.planning.fslip.FslipJumpPlan`) sampled at one time with Python floats, and
placed where the robot is (``placed_point``, ``placed_feet`` of
:mod:`armswing.experiment.phase_references`); and ``blend_reference``. The ``old_*``
functions below are the earlier bodies, on ``StanceTrajectory.sample`` and
``FlightPhase.sample``. Both are compared at random plan times, at the phase boundaries and
beyond them, with ``==`` (NaN where NaN), not with a tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.phase_references import placed_feet, placed_point
from armswing.experiment.references import blend_reference, quintic_blend
from armswing.experiment.run import make_plan
from armswing.fslip import Plan
from armswing.fslip.plan import StanceTrajectory
from armswing.planning.fslip import FINITE_DIFFERENCE_S, FslipJumpPlan, flight_foot_from_com_m
from armswing.robot.robot import load_robot
from armswing.wbc import PointReference


def _xz_to_3d(xz: np.ndarray, y: float = 0.0) -> np.ndarray:
    return np.array([xz[0], y, xz[1]])


def old_blend_reference(
    start_m: np.ndarray, end_m: np.ndarray, t_s: float, duration_s: float
) -> PointReference:
    if duration_s <= 0.0:
        return PointReference(np.array(end_m, dtype=float))
    b, db, ddb = quintic_blend(t_s / duration_s)
    delta = np.asarray(end_m, dtype=float) - np.asarray(start_m, dtype=float)
    return PointReference(
        position_m=start_m + b * delta,
        velocity_m_s=db / duration_s * delta,
        acceleration_m_s2=ddb / duration_s**2 * delta,
    )


def old_stance_com_reference(
    stance: StanceTrajectory, t_plan_s: float, offset_in_world_m: np.ndarray, y_m: float
) -> tuple[PointReference, dict[str, np.ndarray]]:
    t = float(np.clip(t_plan_s, stance.start_s, stance.end_s))
    values = stance.sample(np.array([t]))
    after_end = t_plan_s > stance.end_s
    acc = np.zeros(2) if after_end else values["com_acceleration_in_world_m_s2"][0]
    reference = PointReference(
        position_m=_xz_to_3d(values["com_position_in_world_m"][0] + offset_in_world_m, y_m),
        velocity_m_s=_xz_to_3d(values["com_velocity_in_world_m_s"][0]),
        acceleration_m_s2=_xz_to_3d(acc),
    )
    return reference, values


def old_flight_foot_from_com_m(plan: Plan, t_plan_s: float) -> np.ndarray:
    t = float(np.clip(t_plan_s, plan.takeoff_s, plan.touchdown_s))
    values = plan.flight.sample(np.array([t]))
    return np.asarray(values["foot_position_in_world_m"][0] - values["com_position_in_world_m"][0])


def old_flight_feet_references(
    plan: Plan, t_plan_s: float, lateral_offsets_m: tuple[float, float]
) -> tuple[PointReference, ...]:
    h = FINITE_DIFFERENCE_S
    before = old_flight_foot_from_com_m(plan, t_plan_s - h)
    now = old_flight_foot_from_com_m(plan, t_plan_s)
    after = old_flight_foot_from_com_m(plan, t_plan_s + h)
    vel = (after - before) / (2 * h)
    acc = (after - 2 * now + before) / (h * h)
    return tuple(
        PointReference(_xz_to_3d(now, y), _xz_to_3d(vel), _xz_to_3d(acc)) for y in lateral_offsets_m
    )


def assert_same_array(new: np.ndarray, old: np.ndarray) -> None:
    assert isinstance(new, np.ndarray)
    assert new.shape == old.shape and new.dtype == old.dtype
    assert np.array_equal(new, old, equal_nan=True), (new, old)


def assert_same_reference(new: PointReference, old: PointReference) -> None:
    assert_same_array(new.position_m, old.position_m)
    assert_same_array(new.velocity_m_s, old.velocity_m_s)
    assert_same_array(new.acceleration_m_s2, old.acceleration_m_s2)


def probe_times(start_s: float, end_s: float, seed: int, knots_s: np.ndarray) -> list[float]:
    rng = np.random.default_rng(seed)
    span = end_s - start_s
    h = FINITE_DIFFERENCE_S
    edges = np.array([start_s, end_s])
    times = [
        *knots_s,
        *np.nextafter(knots_s, np.inf),
        *np.nextafter(knots_s, -np.inf),
        *rng.uniform(start_s, end_s, 200),
        *rng.uniform(start_s - 0.5 * span, end_s + 0.5 * span, 100),
        *(edges - h),
        *(edges + h),
        *(edges - 0.5 * h),
        *(edges + 0.5 * h),
        start_s - 1.0,
        end_s + 1.0,
    ]
    return [float(t) for t in times]


@pytest.fixture(scope="module", params=["AS", "NAS"])
def jump_plan(request: pytest.FixtureRequest) -> FslipJumpPlan:
    config = JumpConfig(scenario=request.param)
    made = make_plan(load_robot(config.robot), config)
    assert isinstance(made, FslipJumpPlan)
    return made


@pytest.fixture(scope="module")
def plan(jump_plan: FslipJumpPlan) -> Plan:
    return jump_plan.fslip


def same(new: float, old: float) -> bool:
    return bool(np.array_equal(new, old, equal_nan=True))


@pytest.mark.parametrize("phase", ["jumping", "landing"])
def test_stance_samples_equal_old(jump_plan: FslipJumpPlan, phase: str) -> None:
    plan = jump_plan.fslip
    stance: StanceTrajectory = getattr(plan, phase)
    sampler = jump_plan.push_off if phase == "jumping" else jump_plan.landing
    p = plan.params
    rng = np.random.default_rng(3)
    times = probe_times(stance.start_s, stance.end_s, seed=4, knots_s=stance.time_s)
    for t_s in times:
        offset = rng.normal(size=2) * 0.01
        y_m = float(rng.normal()) * 0.01
        sample = sampler(t_s)
        old, values = old_stance_com_reference(stance, t_s, offset, y_m)
        assert_same_reference(placed_point(sample.com, offset, y_m), old)
        rate = float(values["flywheel_rate_rad_s"][0])
        torque = float(values["flywheel_torque_nm"][0])
        if phase == "landing" and t_s > stance.end_s:
            torque = 0.0  # the landing's torque ends with it; the push-off's is held
        r = float(values["leg_length_m"][0])
        stroke = (r - p.leg_length_crouch_m) / (p.leg_length_extended_m - p.leg_length_crouch_m)
        assert same(sample.swing_angle_rad, float(values["flywheel_angle_rad"][0]))
        assert same(sample.pitch_momentum_nms, p.flywheel_inertia_kg_m2 * rate)
        assert same(sample.pitch_momentum_rate_nm, torque)
        assert same(sample.leg_extension, stroke)
        assert sample.extras.posture_rad is None and sample.extras.contact_forces_n is None


def test_flight_references_equal_old(jump_plan: FslipJumpPlan, plan: Plan) -> None:
    times = probe_times(
        plan.takeoff_s,
        plan.touchdown_s,
        seed=5,
        knots_s=np.linspace(plan.takeoff_s, plan.touchdown_s, 11),
    )
    offsets = (0.081, -0.079)
    for t_s in times:
        assert_same_array(flight_foot_from_com_m(plan, t_s), old_flight_foot_from_com_m(plan, t_s))
        new = placed_feet(jump_plan.flight(t_s).feet_from_com, offsets)
        old = old_flight_feet_references(plan, t_s, offsets)
        assert len(new) == len(old) == 2
        for a, b in zip(new, old, strict=True):
            assert_same_reference(a, b)
        assert new[0].velocity_m_s is not new[1].velocity_m_s  # each foot its own arrays


def test_blend_reference_equals_old() -> None:
    rng = np.random.default_rng(6)
    for _ in range(200):
        start = rng.normal(size=3)
        end = rng.normal(size=3)
        duration = float(rng.uniform(0.1, 2.0))
        t_s = float(rng.uniform(-0.5, 1.5) * duration)
        assert_same_reference(
            blend_reference(start, end, t_s, duration),
            old_blend_reference(start, end, t_s, duration),
        )
    start, end = np.zeros(3), np.array([1, 2, 3])  # integer end
    for duration in (0.0, -1.0, 0.5):
        assert_same_reference(
            blend_reference(start, end, 0.2, duration),
            old_blend_reference(start, end, 0.2, duration),
        )


def test_past_the_take_off_the_reference_is_the_planned_flight(
    jump_plan: FslipJumpPlan, plan: Plan
) -> None:
    """Past the planned take-off the CoM reference is the flight's ballistic CoM: it starts
    where the push-off's ends (position and velocity), falls at g, and is the plan's own
    flight sample at every later time."""
    offset, y = np.array([0.01, -0.002]), 0.03
    end = placed_point(jump_plan.push_off(plan.takeoff_s).com, offset, y)
    start = placed_point(jump_plan.flight(plan.takeoff_s).com, offset, y)
    np.testing.assert_allclose(start.position_m, end.position_m, atol=1e-12)
    np.testing.assert_allclose(start.velocity_m_s, end.velocity_m_s, atol=1e-12)
    g = plan.params.gravity_m_s2
    for s in (0.004, 0.03, 0.1):
        ref = placed_point(jump_plan.flight(plan.takeoff_s + s).com, offset, y)
        flight = plan.sample(plan.takeoff_s + s)
        expected = flight.com_position_in_world_m + offset
        np.testing.assert_allclose(ref.position_m[[0, 2]], expected, atol=1e-12)
        np.testing.assert_allclose(ref.velocity_m_s[[0, 2]], flight.com_velocity_in_world_m_s)
        assert ref.position_m[1] == y and tuple(ref.acceleration_m_s2) == (0.0, 0.0, -g)
        z_free = end.position_m[2] + end.velocity_m_s[2] * s - 0.5 * g * s * s
        assert ref.position_m[2] == pytest.approx(z_free, abs=1e-12)


def test_references_that_stop_changing_are_made_once_to_the_same_bits() -> None:
    """The standing hold, the crouch's held end and the landing past its plan's end are
    the same references every tick (made once, ``PhaseContext.held``): each is the object
    of the tick before, with the values a fresh build gives."""
    from armswing.experiment.phase_references import (
        _crouch_references_at,
        _landing_references_of,
        crouch_references,
        landing_references,
        stand_references,
    )
    from armswing.experiment.run import JumpRun

    run = JumpRun(JumpConfig(scenario="AS"))
    run._update_states(run.sim.reset(run.standing_q))
    ctx, cfg = run.ctx, run.config
    ctx.start()
    ctx.begin_landing(2.0)
    plan = ctx.plan
    assert isinstance(plan, FslipJumpPlan)
    end_s = 2.0 + plan.fslip.landing.end_s - plan.touchdown_s
    crouch_end_s = cfg.stand_s + cfg.crouch_s
    for made, fresh, times in (
        (stand_references, lambda t: stand_references(ctx, t), (0.0, 0.1)),
        (
            crouch_references,
            lambda t: _crouch_references_at(ctx, t - cfg.stand_s),
            (crouch_end_s, crouch_end_s + 0.05, crouch_end_s + 0.25),
        ),
        (
            landing_references,
            lambda t: _landing_references_of(
                ctx, plan._sampled("landing", plan.touchdown_s + (t - 2.0), False)
            ),
            (end_s + 0.001, end_s + 0.2, end_s + 0.5),
        ),
    ):
        first = made(ctx, times[0])
        for t in times:
            refs = made(ctx, t)
            assert refs is first
            want = fresh(t).references
            assert_same_reference(refs.references.com, want.com)
            assert_same_array(refs.references.posture_rad, want.posture_rad)
            assert refs.references.pitch_momentum_nms == want.pitch_momentum_nms
