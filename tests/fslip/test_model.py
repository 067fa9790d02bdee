"""Eqs. (1)-(4): the F-SLIP functions, numeric and symbolic, against physics they must obey."""

from __future__ import annotations

import casadi as ca
import numpy as np

from armswing.fslip.model import (
    fslip_accelerations,
    ground_reaction_force_n,
    leg_geometry,
    leg_length_acceleration_m_s2,
    leg_length_rate_m_s,
    spring_force_n,
    stance_state_derivative,
)

M, INERTIA, K, G = 39.4, 0.0465, 1.0e4, 9.81  # kg, kg m^2, N/m, m/s^2


def random_states(n: int = 50) -> np.ndarray:
    rng = np.random.default_rng(3)
    return np.column_stack(
        [
            rng.uniform(-0.2, 0.2, n),  # x
            rng.uniform(0.5, 0.8, n),  # z
            rng.uniform(-1, 1, n),  # xd
            rng.uniform(-2, 2, n),  # zd
            rng.uniform(-1, 1, n),  # theta
            rng.uniform(-10, 10, n),  # thetad
            rng.uniform(0.6, 0.9, n),  # r0
            rng.uniform(-60, 60, n),  # tau
            rng.uniform(-0.07, 0.07, n),  # cop
        ]
    )


def test_leg_geometry_is_length_and_angle_from_vertical() -> None:
    leg = leg_geometry(np.array([0.3]), np.array([0.4]))
    assert np.isclose(leg.length_m[0], 0.5)
    beta = np.arctan2(0.3, 0.4)  # positive: CoM ahead of the foot
    assert np.isclose(leg.sin_beta[0], np.sin(beta)) and np.isclose(leg.cos_beta[0], np.cos(beta))


def test_spring_force_is_eq_4() -> None:
    assert spring_force_n(1000.0, 0.8, 0.7) == 1000.0 * (0.8 - 0.7)


def test_accelerations_match_eqs_1_to_3_written_with_trigonometry() -> None:
    for x, z, _, _, _, _, r0, tau, _ in random_states():
        r, beta = np.hypot(x, z), np.arctan2(x, z)
        fs = K * (r0 - r)
        acc = fslip_accelerations(M, INERTIA, leg_geometry(x, z), fs, tau, G)
        assert np.isclose(acc.xdd_m_s2, (-tau / r * np.cos(beta) + fs * np.sin(beta)) / M)
        assert np.isclose(acc.zdd_m_s2, -G + (tau / r * np.sin(beta) + fs * np.cos(beta)) / M)
        assert np.isclose(acc.thetadd_rad_s2, tau / INERTIA)


def test_angular_momentum_about_the_foot_changes_only_by_gravity() -> None:
    """d/dt [m (z xd - x zd) + I thetad] = m g x: the flywheel reaction is internal."""
    for x, z, _xd, _zd, _, _, r0, tau, _ in random_states():
        leg = leg_geometry(x, z)
        acc = fslip_accelerations(M, INERTIA, leg, spring_force_n(K, r0, leg.length_m), tau, G)
        dL = M * (z * acc.xdd_m_s2 - x * acc.zdd_m_s2) + INERTIA * acc.thetadd_rad_s2
        assert np.isclose(dL, M * G * x, rtol=1e-10, atol=1e-9)


def test_ground_reaction_force_is_mass_times_acceleration_plus_weight() -> None:
    for x, z, _, _, _, _, r0, tau, _ in random_states():
        leg = leg_geometry(x, z)
        fs = spring_force_n(K, r0, leg.length_m)
        acc = fslip_accelerations(M, INERTIA, leg, fs, tau, G)
        fx, fz = ground_reaction_force_n(leg, fs, tau)
        assert np.isclose(fx, M * acc.xdd_m_s2) and np.isclose(fz, M * (acc.zdd_m_s2 + G))


def test_leg_length_acceleration_matches_finite_differences() -> None:
    """rdd of the cost eq. (11) from the state and the accelerations, checked by differencing r(t)."""
    dt = 1e-5
    for x, z, xd, zd, th, thd, r0, tau, _cop in random_states(20):
        control = [r0, tau, 0.0]

        def deriv(s: np.ndarray, control: list[float] = control) -> np.ndarray:
            return np.array(stance_state_derivative(list(s), control, M, INERTIA, K, G))

        def rk4(s: np.ndarray, h: float) -> np.ndarray:
            k1 = deriv(s)
            k2 = deriv(s + 0.5 * h * k1)
            k3 = deriv(s + 0.5 * h * k2)
            k4 = deriv(s + h * k3)
            return s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        s0 = np.array([x, z, xd, zd, th, thd])
        r = [np.hypot(s[0], s[1]) for s in (rk4(s0, -dt), s0, rk4(s0, dt))]
        rdd_fd = (r[2] - 2 * r[1] + r[0]) / dt**2
        a = deriv(s0)
        rdd = leg_length_acceleration_m_s2(x, z, xd, zd, a[2], a[3])
        rd = leg_length_rate_m_s(x, z, xd, zd)
        assert np.isclose(rd, (r[2] - r[0]) / (2 * dt), rtol=1e-6, atol=1e-8)
        assert np.isclose(rdd, rdd_fd, rtol=1e-3, atol=1e-2)


def test_symbolic_and_numeric_evaluation_agree() -> None:
    s = ca.SX.sym("s", 6)
    u = ca.SX.sym("u", 3)
    f = ca.Function(
        "f",
        [s, u],
        [
            ca.vertcat(
                *stance_state_derivative(
                    [s[i] for i in range(6)], [u[i] for i in range(3)], M, INERTIA, K, G
                )
            )
        ],
    )
    for row in random_states(10):
        state, control = row[:6], row[6:]
        numeric = np.array(stance_state_derivative(list(state), list(control), M, INERTIA, K, G))
        assert np.allclose(np.asarray(f(state, control)).ravel(), numeric, rtol=1e-12)


def test_cop_shifts_the_pivot() -> None:
    """With the foot (CoP) at c, the dynamics are those of a leg from c: x -> x - c."""
    for x, z, xd, zd, th, thd, r0, tau, cop in random_states(10):
        shifted = stance_state_derivative([x, z, xd, zd, th, thd], [r0, tau, cop], M, INERTIA, K, G)
        base = stance_state_derivative(
            [x - cop, z, xd, zd, th, thd], [r0, tau, 0.0], M, INERTIA, K, G
        )
        assert np.allclose(shifted, base)
