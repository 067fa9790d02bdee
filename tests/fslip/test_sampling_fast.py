"""The single-time sampling paths of the control tick equal the whole-array ones bit for bit.

``StanceTrajectory.sample_at`` against ``StanceTrajectory.sample`` and
``FlightPhase.foot_from_com_at`` against ``FlightPhase.sample``, at the knots, next to them,
at random times, at and beyond the phase's ends, and at NaN: every value must be equal
(``==``, NaN where NaN), not close.
"""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest

from armswing.fslip import Plan
from armswing.fslip.flight import FlightPhase
from armswing.fslip.plan import SAMPLE_FIELDS, StancePoint, StanceTrajectory

# StancePoint attribute -> (sample field, column or None for a scalar field)
POINT_ATTRIBUTES: dict[str, tuple[str, int | None]] = {
    "com_x_m": ("com_position_in_world_m", 0),
    "com_z_m": ("com_position_in_world_m", 1),
    "com_vx_m_s": ("com_velocity_in_world_m_s", 0),
    "com_vz_m_s": ("com_velocity_in_world_m_s", 1),
    "com_ax_m_s2": ("com_acceleration_in_world_m_s2", 0),
    "com_az_m_s2": ("com_acceleration_in_world_m_s2", 1),
    "foot_x_m": ("foot_position_in_world_m", 0),
    "foot_z_m": ("foot_position_in_world_m", 1),
    "leg_length_m": ("leg_length_m", None),
    "leg_angle_rad": ("leg_angle_rad", None),
    "flywheel_angle_rad": ("flywheel_angle_rad", None),
    "flywheel_rate_rad_s": ("flywheel_rate_rad_s", None),
    "flywheel_torque_nm": ("flywheel_torque_nm", None),
    "leg_force_n": ("leg_force_n", None),
    "rest_length_m": ("rest_length_m", None),
}


def probe_times(start_s: float, end_s: float, knots_s: np.ndarray, seed: int) -> list[float]:
    """Knots, their float neighbours, midpoints, random times over and past the span, ends."""
    rng = np.random.default_rng(seed)
    span = end_s - start_s
    times = [
        *knots_s,
        *np.nextafter(knots_s, np.inf),
        *np.nextafter(knots_s, -np.inf),
        *(0.5 * (knots_s[1:] + knots_s[:-1])),
        *rng.uniform(start_s, end_s, 300),
        *rng.uniform(start_s - 0.5 * span, end_s + 0.5 * span, 100),
        start_s,
        end_s,
        start_s - 1.0,
        end_s + 1.0,
        -0.0,
        0.0,
        1e3,
        -1e3,
    ]
    return [float(t) for t in times]


def assert_point_equals_sample(stance: StanceTrajectory, t_s: float) -> None:
    point = stance.sample_at(t_s)
    old = stance.sample(np.array([t_s]))
    for name, shape in SAMPLE_FIELDS.items():
        assert point[name].shape == old[name].shape == (1, *shape), name
        assert point[name].dtype == old[name].dtype, name
        assert np.array_equal(point[name], old[name], equal_nan=True), (name, t_s)
    for attribute, (name, column) in POINT_ATTRIBUTES.items():
        value = getattr(point, attribute)
        assert isinstance(value, float), attribute
        expected = old[name][0] if column is None else old[name][0, column]
        assert np.array_equal(value, expected, equal_nan=True), (attribute, t_s)
    clipped = float(np.clip(t_s, stance.start_s, stance.end_s))
    assert np.array_equal(point.t_s, clipped, equal_nan=True)


def random_stance(seed: int, n: int) -> StanceTrajectory:
    """A stance phase of ``n`` knots at random (non-uniform) times with random values."""
    rng = np.random.default_rng(seed)
    time_s = np.cumsum(rng.uniform(0.001, 0.05, n)) + rng.uniform(-1.0, 1.0)
    return StanceTrajectory(
        phase="jumping",
        time_s=time_s,
        com_position_in_world_m=rng.normal(size=(n, 2)),
        com_velocity_in_world_m_s=rng.normal(size=(n, 2)),
        com_acceleration_in_world_m_s2=rng.normal(size=(n, 2)) * 10.0,
        flywheel_angle_rad=rng.normal(size=n),
        flywheel_rate_rad_s=rng.normal(size=n),
        flywheel_torque_nm=rng.normal(size=n) * 5.0,
        rest_length_m=rng.uniform(0.3, 0.6, n),
        leg_force_n=rng.uniform(0.0, 300.0, n),
        cop_in_world_m=rng.normal(size=(n, 2)) * 0.01,
        feet_midpoint_in_world_m=np.zeros(2),
        flywheel_inertia_kg_m2=float(rng.uniform(0.01, 0.5)),
    )


@pytest.mark.parametrize("phase", ["jumping", "landing"])
def test_stance_sample_at_equals_sample(plan: Plan, phase: str) -> None:
    stance: StanceTrajectory = getattr(plan, phase)
    for t_s in probe_times(stance.start_s, stance.end_s, stance.time_s, seed=len(phase)):
        assert_point_equals_sample(stance, t_s)


@pytest.mark.parametrize(("seed", "n"), [(0, 2), (1, 3), (2, 5), (3, 17), (4, 40)])
def test_stance_sample_at_equals_sample_on_random_knots(seed: int, n: int) -> None:
    stance = random_stance(seed, n)
    for t_s in probe_times(stance.start_s, stance.end_s, stance.time_s, seed=seed):
        assert_point_equals_sample(stance, t_s)


def test_stance_sample_at_nan_and_numpy_times(plan: Plan) -> None:
    assert_point_equals_sample(plan.jumping, float("nan"))
    point = plan.jumping.sample_at(np.float64(0.5 * plan.takeoff_s))
    assert isinstance(point.com_x_m, float)
    assert_point_equals_sample(plan.jumping, 0.5 * plan.takeoff_s)


def test_stance_point_is_the_sample_mapping(plan: Plan) -> None:
    t_s = 0.37 * plan.takeoff_s
    point = plan.jumping.sample_at(t_s)
    old = plan.jumping.sample(np.array([t_s]))
    assert isinstance(point, StancePoint)
    assert list(point) == list(SAMPLE_FIELDS) == list(point.keys())
    assert len(point) == len(SAMPLE_FIELDS)
    assert "leg_length_m" in point and "phase" not in point
    assert dict(point).keys() == old.keys()
    with pytest.raises(KeyError):
        point["phase"]
    assert "StancePoint" in repr(point)


def test_stance_cache_follows_each_phase_object(plan: Plan) -> None:
    moved = dataclasses.replace(
        plan.landing, com_position_in_world_m=plan.landing.com_position_in_world_m + 1.0
    )
    t_s = 0.5 * (plan.landing.start_s + plan.landing.end_s)
    assert moved.sample_at(t_s).com_x_m != plan.landing.sample_at(t_s).com_x_m
    assert_point_equals_sample(moved, t_s)


def old_foot_from_com(flight: FlightPhase, t_s: float) -> np.ndarray:
    values = flight.sample(np.array([t_s]))
    return np.asarray(values["foot_position_in_world_m"][0] - values["com_position_in_world_m"][0])


def assert_foot_from_com_equal(flight: FlightPhase, t_s: float) -> None:
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero-length flight: s / 0
        new = flight.foot_from_com_at(t_s)
        old = old_foot_from_com(flight, t_s)
    assert all(isinstance(v, float) for v in new)
    assert np.array_equal(np.array(new), old, equal_nan=True), t_s


def test_flight_foot_from_com_at_equals_sample(plan: Plan) -> None:
    flight = plan.flight
    start, end = flight.start_s, flight.start_s + flight.duration_s
    for t_s in probe_times(start, end, np.linspace(start, end, 7), seed=7):
        assert_foot_from_com_equal(flight, t_s)
    assert_foot_from_com_equal(flight, float("nan"))


@pytest.mark.parametrize("seed", range(5))
def test_flight_foot_from_com_at_equals_sample_on_random_flights(seed: int) -> None:
    rng = np.random.default_rng(seed)
    flight = FlightPhase(
        start_s=float(rng.uniform(0.0, 1.0)),
        duration_s=float(rng.uniform(0.05, 0.6)),
        takeoff_com_in_world_m=(float(rng.normal()), float(rng.uniform(0.3, 1.0))),
        takeoff_com_velocity_in_world_m_s=(float(rng.normal()), float(rng.uniform(0.0, 3.0))),
        leg_length_m=float(rng.uniform(0.3, 0.8)),
        takeoff_leg_angle_rad=float(rng.uniform(-0.5, 0.5)),
        landing_leg_angle_rad=float(rng.uniform(-0.5, 0.5)),
        flywheel_angle_rad=float(rng.normal()),
        flywheel_rate_rad_s=float(rng.normal()),
        gravity_m_s2=float(rng.uniform(9.0, 10.0)),
    )
    start, end = flight.start_s, flight.start_s + flight.duration_s
    for t_s in probe_times(start, end, np.linspace(start, end, 9), seed=seed):
        assert_foot_from_com_equal(flight, t_s)


def test_flight_foot_from_com_at_zero_duration(plan: Plan) -> None:
    flight = dataclasses.replace(plan.flight, duration_s=0.0)
    for t_s in (flight.start_s - 0.1, flight.start_s, flight.start_s + 0.1):
        assert_foot_from_com_equal(flight, t_s)


def test_the_sampling_cache_is_not_pickled(plan: Plan) -> None:
    t_s = 0.5 * (plan.landing.start_s + plan.landing.end_s)
    before = plan.landing.sample_at(t_s)
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        loaded = pickle.loads(pickle.dumps(plan, protocol=protocol))
        assert "_knots" not in vars(loaded.landing)
        assert loaded.landing.sample_at(t_s).com_x_m == before.com_x_m
    copied = copy.deepcopy(plan.landing)
    assert "_knots" not in vars(copied)
    assert_point_equals_sample(copied, t_s)
