"""The flight phase's closed forms (eqs. 12-13 and ballistics), each against its defining
relation rather than against another formula of the module."""

from __future__ import annotations

import math

import numpy as np
import pytest

from armswing.fslip.flight import (
    FlightPhase,
    ballistic_flight_time_s,
    capture_point_m,
    landing_leg_angle_rad,
    solve_flight,
    takeoff_vertical_speed_m_s,
    touchdown_com_height_m,
)

G = 9.81


def test_touchdown_height_puts_the_foot_at_the_capture_point_on_a_leg_of_length_r() -> None:
    for vx, r in ((0.3, 0.8), (1.2, 0.6), (0.0, 0.9)):
        z = touchdown_com_height_m(vx, r, G)
        x_cp = capture_point_m(vx, z, G)  # eq. (13)
        assert math.hypot(x_cp, z) == pytest.approx(r, rel=1e-12)  # the leg has length r
        assert 0.0 < z <= r
    assert touchdown_com_height_m(0.0, 0.8, G) == pytest.approx(0.8)


def test_landing_angle_puts_the_foot_ahead_of_the_com() -> None:
    """Eq. (12) in the vertical convention of eqs. (1)-(2): x_com - x_foot = r sin(beta)."""
    r, x_cp = 0.8, 0.2
    beta = landing_leg_angle_rad(x_cp, r)
    assert beta < 0.0 and r * math.sin(beta) == pytest.approx(-x_cp)
    assert landing_leg_angle_rad(0.0, r) == 0.0


def test_ballistic_rise_and_fall() -> None:
    vz = takeoff_vertical_speed_m_s(1.0, 0.8, G)
    assert vz**2 == pytest.approx(2 * G * 0.2)  # rises 0.2 m
    assert takeoff_vertical_speed_m_s(0.7, 0.8, G) == 0.0  # an apex below: no rise
    for z_td in (0.8, 0.7, 0.9):
        t = ballistic_flight_time_s(vz, 0.8, z_td, G)
        assert 0.8 + vz * t - 0.5 * G * t * t == pytest.approx(z_td, abs=1e-12)
        assert vz - G * t <= 0.0  # the descending root
    # an apex below the touchdown height: the flight ends at the apex
    assert ballistic_flight_time_s(1.0, 0.8, 2.0, G) == pytest.approx(1.0 / G)


def test_solve_flight_satisfies_the_relations_it_solves() -> None:
    x_tf, z_tf, apex, foot_x, r = 0.05, 0.78, 0.93, 0.25, 0.8
    fl = solve_flight((x_tf, z_tf), apex, foot_x, r, G)
    assert fl.vz_m_s**2 == pytest.approx(2 * G * (apex - z_tf))
    T = fl.duration_s
    assert z_tf + fl.vz_m_s * T - 0.5 * G * T * T == pytest.approx(fl.touchdown_height_m, abs=1e-9)
    x_td = x_tf + fl.vx_m_s * T
    x_cp = fl.vx_m_s * math.sqrt(fl.touchdown_height_m / G)  # eq. (13)
    assert x_td + x_cp == pytest.approx(foot_x, abs=1e-9)
    assert math.hypot(x_cp, fl.touchdown_height_m) == pytest.approx(r, abs=1e-9)
    assert fl.vx_m_s > 0.0 and fl.vz_m_s / G < T  # lands after the apex


def test_flight_phase_samples_are_ballistic_with_the_leg_swinging_linearly() -> None:
    phase = FlightPhase(
        start_s=1.0,
        duration_s=0.4,
        takeoff_com_in_world_m=(0.1, 0.8),
        takeoff_com_velocity_in_world_m_s=(0.3, 1.5),
        leg_length_m=0.7,
        takeoff_leg_angle_rad=0.2,
        landing_leg_angle_rad=-0.1,
        flywheel_angle_rad=0.05,
        flywheel_rate_rad_s=2.0,
        gravity_m_s2=G,
    )
    t = np.array([1.0, 1.1, 1.4, 1.5])
    out = phase.sample(t)
    s = t - 1.0
    np.testing.assert_allclose(out["com_position_in_world_m"][:, 0], 0.1 + 0.3 * s)
    np.testing.assert_allclose(out["com_position_in_world_m"][:, 1], 0.8 + 1.5 * s - 0.5 * G * s**2)
    np.testing.assert_allclose(out["com_velocity_in_world_m_s"][:, 1], 1.5 - G * s)
    np.testing.assert_allclose(out["com_velocity_in_world_m_s"][:, 0], 0.3)
    np.testing.assert_allclose(out["com_acceleration_in_world_m_s2"], [[0.0, -G]] * 4)
    np.testing.assert_allclose(out["leg_angle_rad"], [0.2, 0.125, -0.1, -0.1])  # held after
    beta = out["leg_angle_rad"]
    foot = out["foot_position_in_world_m"]
    com = out["com_position_in_world_m"]
    np.testing.assert_allclose(com[:, 0] - foot[:, 0], 0.7 * np.sin(beta))
    np.testing.assert_allclose(com[:, 1] - foot[:, 1], 0.7 * np.cos(beta))
    np.testing.assert_allclose(out["flywheel_angle_rad"], 0.05 + 2.0 * s)
    np.testing.assert_allclose(out["flywheel_rate_rad_s"], 2.0)
    before = phase.sample(np.array([0.9]))  # before take-off the leg holds its take-off angle
    np.testing.assert_allclose(before["leg_angle_rad"], [0.2])
    for key in ("flywheel_torque_nm", "leg_force_n"):
        np.testing.assert_array_equal(out[key], 0.0)
    np.testing.assert_allclose(out["leg_length_m"], 0.7)
    np.testing.assert_allclose(out["rest_length_m"], 0.7)
