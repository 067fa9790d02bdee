"""The Plan: one time base, sampling consistent with the knots, save/load, warm start."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from armswing.errors import ConfigError
from armswing.fslip import JumpPlanner, JumpTarget, Plan
from armswing.fslip.plan import SAMPLE_FIELDS, StanceTrajectory


def test_phases_share_one_time_base(plan: Plan) -> None:
    assert plan.phase_start_s["jumping"] == 0.0
    assert plan.phase_end_s["jumping"] == plan.phase_start_s["flight"] == plan.takeoff_s
    assert plan.phase_end_s["flight"] == plan.phase_start_s["landing"] == plan.touchdown_s
    assert plan.touchdown_s - plan.takeoff_s == pytest.approx(plan.flight.duration_s)
    assert plan.sample(0.0).phase == "jumping"
    assert plan.sample(0.5 * (plan.takeoff_s + plan.touchdown_s)).phase == "flight"
    assert plan.sample(plan.duration_s).phase == "landing"


def test_sampling_at_knots_returns_the_knots(plan: Plan) -> None:
    for tr in (plan.jumping, plan.landing):
        inner = tr.time_s[1:-1]  # the ends belong to the neighbouring phase boundaries
        s = plan.sample_many(inner)
        assert np.allclose(
            s["com_position_in_world_m"], tr.com_position_in_world_m[1:-1], atol=1e-12
        )
        assert np.allclose(
            s["com_velocity_in_world_m_s"], tr.com_velocity_in_world_m_s[1:-1], atol=1e-12
        )
        assert np.allclose(s["flywheel_torque_nm"], tr.flywheel_torque_nm[1:-1], atol=1e-12)
        assert np.allclose(s["leg_force_n"], tr.leg_force_n[1:-1], atol=1e-9)


def test_sampling_is_continuous_across_phases(plan: Plan) -> None:
    eps = 1e-9
    for t in (plan.takeoff_s, plan.touchdown_s):
        before, after = plan.sample(t - eps), plan.sample(t + eps)
        assert np.allclose(before.com_position_in_world_m, after.com_position_in_world_m, atol=1e-7)
        assert np.allclose(
            before.com_velocity_in_world_m_s, after.com_velocity_in_world_m_s, atol=1e-6
        )
        assert before.flywheel_angle_rad == pytest.approx(after.flywheel_angle_rad, abs=1e-6)
        assert before.flywheel_rate_rad_s == pytest.approx(after.flywheel_rate_rad_s, abs=1e-6)
    # the swing foot leaves from the take-off CoP; the sole lands centred on the capture point
    # and the CoP may then be anywhere on it
    takeoff = plan.sample(plan.takeoff_s + eps)
    assert np.allclose(takeoff.foot_position_in_world_m, plan.jumping.cop_in_world_m[-1], atol=1e-6)


def test_sampled_velocity_is_the_derivative_of_the_sampled_position(plan: Plan) -> None:
    """Trapezoidal interpolation: d/dt of the quadratic position is the linear interpolation of
    the velocity knots, which differs from the quadratic velocity by at most
    ``|a_i+1 - a_i| dT / 8`` (at mid-interval)."""
    t = np.linspace(0.0, plan.duration_s, 8001)
    s = plan.sample_many(t)
    dpos = np.gradient(s["com_position_in_world_m"], t, axis=0)
    inside = np.ones(len(t), bool)
    for tb in (plan.takeoff_s, plan.touchdown_s):
        inside &= np.abs(t - tb) > 2 * (t[1] - t[0])
    bound = (
        max(
            np.abs(np.diff(tr.com_acceleration_in_world_m_s2, axis=0)).max() * np.diff(tr.time_s)[0]
            for tr in (plan.jumping, plan.landing)
        )
        / 8.0
    )
    error = np.abs(dpos - s["com_velocity_in_world_m_s"])[inside].max()
    assert error <= 1.01 * bound + 1e-4


def test_flight_is_ballistic_and_the_leg_reaches_the_landing_foot(plan: Plan) -> None:
    g = plan.params.gravity_m_s2
    t = np.linspace(plan.takeoff_s + 0.01, plan.touchdown_s - 0.01, 50)
    s = plan.sample_many(t)
    assert np.allclose(s["com_acceleration_in_world_m_s2"], [0.0, -g])
    assert np.allclose(s["leg_length_m"], plan.params.leg_length_extended_m)
    assert np.all(s["leg_force_n"] == 0.0) and np.all(s["flywheel_torque_nm"] == 0.0)
    end = plan.sample(plan.touchdown_s - 1e-12)
    assert np.allclose(end.foot_position_in_world_m, plan.landing_foot_in_world_m, atol=1e-6)


def test_sample_has_every_quantity_with_units(plan: Plan) -> None:
    sample = plan.sample(0.2)
    for name, shape in SAMPLE_FIELDS.items():
        assert np.shape(getattr(sample, name)) == shape


def test_save_load_round_trip(plan: Plan, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = plan.save(tmp_path / "plan.json")
    loaded = Plan.load(path)
    assert loaded.arm_swing == plan.arm_swing and loaded.cost == plan.cost
    assert loaded.params == plan.params and loaded.settings == plan.settings
    for name in ("time_s", "com_position_in_world_m", "flywheel_torque_nm", "cop_in_world_m"):
        assert np.array_equal(getattr(loaded.jumping, name), getattr(plan.jumping, name))
        assert np.array_equal(getattr(loaded.landing, name), getattr(plan.landing, name))
    t = np.linspace(0.0, plan.duration_s, 97)
    a, b = plan.sample_many(t), loaded.sample_many(t)
    for name in SAMPLE_FIELDS:
        assert np.array_equal(a[name], b[name])
    again = loaded.save(tmp_path / "again.json")
    assert again.read_bytes() == path.read_bytes()  # deterministic


def test_load_refuses_what_is_not_a_plan(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError, match=r"does not exist: expected a JSON file"):
        Plan.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ConfigError, match=r"is not valid JSON"):
        Plan.load(bad)
    bad.write_text('{"format": "something-else"}')
    with pytest.raises(ConfigError, match=r"has format 'something-else'; expected"):
        Plan.load(bad)


def test_warm_start_replans_a_neighbour_to_the_cold_answer(
    planner: JumpPlanner, plan_as: Plan, check_stance: Callable[[Plan, StanceTrajectory], None]
) -> None:
    target = JumpTarget(0.155, 0.105)
    warm = planner.plan(target, arm_swing=True, warm_start=plan_as)
    cold = planner.plan(target, arm_swing=True)
    assert warm.solver["warm_started"] and not cold.solver["warm_started"]
    # the NLP is not convex: warm and cold may stop at neighbouring local optima
    assert warm.cost == pytest.approx(cold.cost, rel=1e-3)
    assert np.allclose(
        warm.takeoff_velocity_in_world_m_s, cold.takeoff_velocity_in_world_m_s, atol=5e-3
    )
    check_stance(warm, warm.jumping)
    check_stance(warm, warm.landing)


def test_warm_start_from_a_loaded_plan(planner: JumpPlanner, plan_nas: Plan, tmp_path) -> None:  # type: ignore[no-untyped-def]
    loaded = Plan.load(plan_nas.save(tmp_path / "nas.json"))
    replan = planner.plan(JumpTarget(0.15, 0.10), arm_swing=False, warm_start=loaded)
    assert replan.solver["warm_started"]
    assert replan.cost == pytest.approx(plan_nas.cost, rel=1e-3)


def test_knot_table_covers_the_three_phases(plan: Plan) -> None:
    table = plan.knots()
    n = len(table["t_s"])
    assert n == len(plan.jumping.time_s) + len(plan.landing.time_s) + plan.settings.flight_knots - 2
    assert np.all(np.diff(table["t_s"]) >= 0.0)
    assert list(dict.fromkeys(table["phase"])) == ["jumping", "flight", "landing"]
    for name, shape in SAMPLE_FIELDS.items():
        assert table[name].shape == (n, *shape)
    flight = table["phase"] == "flight"
    assert np.all(table["leg_force_n"][flight] == 0.0)
