"""Re-integrate the planned controls through eqs. (1)-(4) with SciPy and compare.

Controls (rest length r0, torque tau, CoP) are interpolated linearly between knots, as the
trapezoidal transcription assumes. Tolerances (trapezoidal error, O(dT^2)): take-off
velocity within 1 %, CoM positions within 2 mm, CoM velocities within 0.03 m/s, flywheel
angle within 0.1 rad, flywheel rate within 1e-4 rad/s (trapezoidal is exact for a linear
torque; what is left is the integrator at the kinks of the interpolated controls)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from armswing.fslip import Plan
from armswing.fslip.model import stance_state_derivative
from armswing.fslip.plan import StanceTrajectory


def reintegrate(plan: Plan, tr: StanceTrajectory) -> tuple[np.ndarray, np.ndarray]:
    p = plan.params
    t = tr.time_s
    X = np.column_stack(
        [
            tr.com_position_in_world_m,
            tr.com_velocity_in_world_m_s,
            tr.flywheel_angle_rad,
            tr.flywheel_rate_rad_s,
        ]
    )
    U = np.column_stack([tr.rest_length_m, tr.flywheel_torque_nm, tr.cop_in_world_m[:, 0]])

    def rhs(ti: float, x: np.ndarray) -> list[float]:
        u = [float(np.interp(ti, t, U[:, j])) for j in range(U.shape[1])]
        return stance_state_derivative(
            list(x),
            u,
            p.mass_kg,
            p.flywheel_inertia_kg_m2,
            plan.settings.spring_stiffness_n_m,
            p.gravity_m_s2,
        )

    sol = solve_ivp(rhs, (t[0], t[-1]), X[0], t_eval=t, method="DOP853", rtol=1e-10, atol=1e-12)
    assert sol.success
    return sol.y.T, X


def check(simulated: np.ndarray, planned: np.ndarray) -> None:
    err = np.abs(simulated - planned)
    assert err[:, 0:2].max() < 2e-3
    assert err[:, 2:4].max() < 3e-2
    assert err[:, 4].max() < 0.1
    assert err[:, 5].max() < 1e-4


def test_jumping_phase_reproduces_the_takeoff_velocity(plan: Plan) -> None:
    simulated, planned = reintegrate(plan, plan.jumping)
    check(simulated, planned)
    v_sim, v_plan = simulated[-1, 2:4], plan.takeoff_velocity_in_world_m_s
    assert np.linalg.norm(v_sim - v_plan) <= 0.01 * np.linalg.norm(v_plan)
    assert np.all(np.abs(v_sim - v_plan) <= 0.01 * np.abs(v_plan))  # each component within 1 %


def test_landing_phase_reproduces_the_states(plan: Plan) -> None:
    simulated, planned = reintegrate(plan, plan.landing)
    check(simulated, planned)
