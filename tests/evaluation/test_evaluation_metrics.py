"""The pure metric functions on signals whose answer is known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from armswing.errors import ArmswingError
from armswing.evaluation import metrics as m
from armswing.fslip.model import GRAVITY_M_S2

G = GRAVITY_M_S2
DT = 0.001


def ballistic_jump(stance_s: float, vz0: float, vx0: float, z_stand: float):
    """Constant-acceleration push-off from rest, then ballistic flight back to take-off height."""
    flight_s = 2.0 * vz0 / G
    n_stance, n_flight = round(stance_s / DT), round(flight_s / DT)
    t = np.arange(n_stance + n_flight + 200) * DT
    phase = np.array(["jumping"] * n_stance + ["flight"] * n_flight + ["landing"] * 200)
    t_to = n_stance * DT
    z = np.where(
        t < t_to,
        z_stand + 0.5 * (vz0 / stance_s) * t**2,
        z_stand + 0.5 * vz0 * stance_s + vz0 * (t - t_to) - 0.5 * G * (t - t_to) ** 2,
    )
    x = np.where(t < t_to, 0.5 * (vx0 / stance_s) * t**2, 0.5 * vx0 * stance_s + vx0 * (t - t_to))
    return t, phase, x, z, n_flight * DT


def test_hdma_of_a_ballistic_jump_matches_eq_37_in_closed_form() -> None:
    stance_s, vz0, vx0, z_stand = 0.25, 1.5, 0.4, 0.7
    t, phase, x, z, flight_s = ballistic_jump(stance_s, vz0, vx0, z_stand)
    ph = m.phase_times_s(t, phase)
    assert ph.stance_duration_s == pytest.approx(stance_s, abs=1e-12)
    assert ph.flight_duration_s == pytest.approx(2 * vz0 / G, abs=DT)
    in_flight = phase == "flight"
    h = m.apex_height_m(z[in_flight], z_stand)
    h_exact = 0.5 * vz0 * stance_s + vz0**2 / (2 * G)
    assert h == pytest.approx(h_exact, abs=1e-5)
    i_td = int(np.argmax(phase == "landing"))
    d = x[i_td] - x[0]
    d_exact = 0.5 * vx0 * stance_s + vx0 * flight_s
    assert d == pytest.approx(d_exact, abs=1e-6)
    hdma = m.hdma_m_per_s(h, d, ph.stance_duration_s, ph.flight_duration_s)
    expected = math.hypot(h_exact, d_exact) / (stance_s + 2 * vz0 / G)
    assert hdma == pytest.approx(expected, rel=2e-3)


def test_vertical_agility_is_height_over_stance_plus_apogee() -> None:
    stance_s, vz0 = 0.3, 2.0
    t, phase, _, z, _ = ballistic_jump(stance_s, vz0, 0.0, 0.8)
    t_to = m.phase_times_s(t, phase).takeoff_s
    t_apogee = float(t[np.argmax(z)]) - t_to
    assert t_apogee == pytest.approx(vz0 / G, abs=DT)
    h = m.apex_height_m(z, 0.8)
    value = m.vertical_jumping_agility_m_per_s(h, stance_s, t_apogee)
    h_exact = 0.5 * vz0 * stance_s + vz0**2 / (2 * G)
    assert value == pytest.approx(h_exact / (stance_s + vz0 / G), rel=1e-3)


@pytest.mark.parametrize(
    "args",
    [
        (0.1, 0.1, 0.3, 0.0),  # no flight
        (0.1, 0.1, 0.0, 0.3),  # no stance
        (0.1, 0.1, math.nan, 0.3),  # no jumping phase
        (math.nan, 0.1, 0.3, 0.3),
    ],
)
def test_hdma_without_flight_or_stance_is_nan(args: tuple[float, ...]) -> None:
    assert math.isnan(m.hdma_m_per_s(*args))


def test_phase_times_of_a_run_without_flight_are_nan() -> None:
    t = np.arange(5) * DT
    ph = m.phase_times_s(t, np.array(["stand", "jumping", "jumping", "jumping", "jumping"]))
    assert ph.jumping_s == pytest.approx(DT)
    assert math.isnan(ph.takeoff_s) and math.isnan(ph.flight_duration_s)


def test_settling_time_of_an_exponential_is_tau_log_a_over_eps() -> None:
    tau, a, eps, t0 = 0.4, 2.0, 0.01, 0.5
    t = np.arange(0, 6.0, DT)
    s = np.where(t < t0, 0.0, a * np.exp(-(t - t0) / tau))
    s[t < t0] = 5.0  # out of the band before touch-down: ignored
    settle = m.settling_time_s(t, s, eps, t0, dwell_s=0.3)
    assert settle - t0 == pytest.approx(tau * math.log(a / eps), abs=1e-4)


def test_settling_time_of_a_decaying_sinusoid_is_its_last_exit_from_the_band() -> None:
    a, sigma, omega, eps = 1.0, 2.0, 20.0, 0.01
    t = np.arange(0, 5.0, DT)
    s = a * np.exp(-sigma * t) * np.cos(omega * t)
    settle = m.settling_time_s(t, s, eps, 0.0, dwell_s=0.5)
    # the peaks of |s| are at omega t = k pi - atan(sigma / omega); the last one above eps
    phi = math.atan(sigma / omega)
    peak = a * omega / math.hypot(sigma, omega)
    k = max(k for k in range(1, 100) if peak * math.exp(-sigma * (k * math.pi - phi) / omega) > eps)
    t_k = (k * math.pi - phi) / omega

    def f(x: float) -> float:
        return a * math.exp(-sigma * x) * abs(math.cos(omega * x)) - eps

    exact = brentq(f, t_k, t_k + math.pi / (2 * omega))
    assert settle == pytest.approx(exact, abs=2e-4)
    # and the envelope bound: after tau ln(a/eps) it can no longer leave
    assert settle <= math.log(a / eps) / sigma


def test_settling_time_is_nan_if_never_at_rest_or_the_log_ends_too_soon() -> None:
    t = np.arange(0, 3.0, DT)
    assert math.isnan(m.settling_time_s(t, 0.5 * np.sin(10 * t), 0.01, 0.0, 0.3))
    late = np.where(t < 2.9, 1.0, 0.0)  # at rest only for the last 0.1 s
    assert math.isnan(m.settling_time_s(t, late, 0.01, 0.0, 0.3))
    assert m.settling_time_s(t, late, 0.01, 0.0, 0.05) == pytest.approx(2.9, abs=DT)


def test_settling_time_of_a_signal_already_at_rest_is_the_start() -> None:
    t = np.arange(0, 2.0, DT)
    assert m.settling_time_s(t, np.zeros_like(t), 0.01, 0.7, 0.3) == pytest.approx(0.7)


def test_settling_time_rejects_bad_parameters_by_name() -> None:
    t = np.arange(0, 1.0, DT)
    with pytest.raises(ArmswingError, match=r"threshold must be positive, got 0\.0"):
        m.settling_time_s(t, t, 0.0, 0.0, 0.1)
    with pytest.raises(ArmswingError, match="time_s has shape"):
        m.settling_time_s(t[:-1], t, 0.1, 0.0, 0.1)


def test_stabilization_time_is_the_latest_of_the_signals() -> None:
    t = np.arange(0, 8.0, DT)
    td = 1.0
    tau = {"vx": 0.2, "vz": 0.5, "pitch": 0.3}
    signals = {k: np.where(t < td, 1.0, np.exp(-(t - td) / v)) for k, v in tau.items()}
    eps = {"vx": 0.01, "vz": 0.02, "pitch": 0.05}
    result = m.stabilization_time_s(t, signals, eps, td, 0.3)
    expected = {k: tau[k] * math.log(1 / eps[k]) for k in tau}
    for k in tau:
        assert result.per_signal_s[k] == pytest.approx(expected[k], abs=1e-4)
    assert result.duration_s == pytest.approx(max(expected.values()), abs=1e-4)
    assert result.rest_time_s == pytest.approx(td + max(expected.values()), abs=1e-4)
    signals["vx"] = np.sin(t)
    assert math.isnan(m.stabilization_time_s(t, signals, eps, td, 0.3).duration_s)


def test_tlse_sum_and_integral_of_a_rectified_sine() -> None:
    a, omega, periods = 0.3, 2 * math.pi * 2.0, 4
    n = round(periods * 2 * math.pi / omega / DT)
    t = np.arange(n + 1) * DT
    s = a * np.sin(omega * t)
    integral_exact = 2 * a * (2 * periods) / omega  # each half period contributes 2a/omega
    assert m.tlse_integral(t, s) == pytest.approx(integral_exact, rel=1e-4)
    # the sum over samples is the integral times the sampling rate
    assert m.tlse_sum(s) == pytest.approx(integral_exact / DT, rel=1e-3)
    assert m.tlse_sum(np.full(100, -0.2), steady_state=0.1) == pytest.approx(30.0)


def test_absolute_work_under_constant_torque_and_speed() -> None:
    t = np.arange(0, 2.0 + DT / 2, DT)
    tau = np.column_stack([np.full_like(t, 10.0), np.full_like(t, -3.0)])
    qd = np.column_stack([np.full_like(t, 2.0), np.full_like(t, 4.0)])
    work = m.absolute_joint_work_j(t, tau, qd)
    np.testing.assert_allclose(work, [10 * 2 * 2.0, 3 * 4 * 2.0], rtol=1e-12)
    # negative (braking) work counts as spent energy: flipping the speed changes nothing
    np.testing.assert_allclose(m.absolute_joint_work_j(t, tau, -qd), work, rtol=1e-12)
    first_half = t < 1.0 - DT / 2
    np.testing.assert_allclose(
        m.absolute_joint_work_j(t, tau, qd, first_half), [20.0, 12.0], rtol=1e-9
    )
    power = m.limb_power_w(tau, qd)
    np.testing.assert_allclose(power, 32.0)
    np.testing.assert_allclose(m.limb_power_w(tau, qd, absolute=False), 8.0)


def test_joint_power_rejects_mismatched_shapes() -> None:
    with pytest.raises(ArmswingError, match=r"tau_nm has shape \(3,\) and qd_rad_s \(4,\)"):
        m.joint_power_w(np.zeros(3), np.zeros(4))


def test_foot_slip_is_the_largest_drift_within_a_contact() -> None:
    n = 300
    xy = np.zeros((n, 2))
    contact = np.zeros(n, dtype=bool)
    contact[0:100] = True
    xy[0:100, 0] = np.linspace(0.0, 0.004, 100)  # 4 mm drift along x
    contact[150:300] = True
    xy[150:300, 0] = 1.0  # a new contact elsewhere: no drift within it
    xy[150:300, 1] = np.linspace(0.0, 0.003, 150)  # 3 mm along y
    assert m.foot_slip_m(xy, contact) == pytest.approx(0.004)
    assert m.foot_slip_m(xy, np.zeros(n, dtype=bool)) == 0.0


def test_friction_ratio_and_relative_change() -> None:
    f = np.array([[3.0, 4.0, 10.0], [1.0, 0.0, 0.5]])
    ratio = m.friction_ratio(f, 1.0)
    assert ratio[0] == pytest.approx(0.5) and math.isnan(ratio[1])
    assert m.relative_change(0.9, 1.0) == pytest.approx(-0.1)
    assert math.isnan(m.relative_change(1.0, 0.0))


def test_positive_work_and_time_at_limits_in_closed_form() -> None:
    from armswing.evaluation.metrics import (
        positive_joint_work_j,
        settling_past_s,
        time_at_joint_limits_s,
    )

    # tau = 2 N m; qd = +1 rad/s on [0, 0.5), -1 rad/s on [0.5, 1]: the motor puts 2 W in
    # for 0.5 s (1 J) and brakes the rest (no positive work), up to the switching interval.
    t = np.linspace(0.0, 1.0, 1001)
    qd = np.where(t < 0.5, 1.0, -1.0)
    tau = np.full_like(t, 2.0)
    assert float(positive_joint_work_j(t, tau, qd)) == pytest.approx(1.0, abs=2e-3)
    assert float(m.absolute_joint_work_j(t, tau, qd)) == pytest.approx(2.0, abs=1e-12)
    # q ramps 0 -> 1 rad in 1 s; upper limit 0.8 rad, margin 0.05: at the limit from 0.75 s
    q = t[:, None]
    at = time_at_joint_limits_s(t, q, np.array([-1.0]), np.array([0.8]), 0.05)
    assert at == pytest.approx(0.25, abs=1.5e-3)
    assert time_at_joint_limits_s(t, q, np.array([-1.0]), np.array([2.0]), 0.05) == 0.0
    assert settling_past_s(2.5, 2.0) == 0.5 and math.isnan(settling_past_s(math.nan, 2.0))
