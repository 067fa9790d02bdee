"""First guesses of the stance phases' programs, computed from the target alone.

Each guess is a CoM path on the knots of a :class:`~armswing.fslip.stance.StanceGrid`
(its velocity and acceleration written with it) and the rest lengths that give the leg
force closest to that acceleration (tau = 0): the jumping phase's quadratic push-off to a
ballistic flight that reaches the target, the landing's cubic braking to rest, a series'
rebound as a cubic from the touch-down to the take-off of its flight. IPOPT starts there
on a cold solve (:mod:`armswing.fslip.planner`).
"""

from __future__ import annotations

import math

import numpy as np

from armswing.fslip.flight import solve_flight
from armswing.fslip.model import NX, leg_geometry
from armswing.fslip.params import FslipParams, PlannerSettings
from armswing.fslip.stance import StanceGrid, StanceGuess, foot_range_m


def crouched_rest_state(params: FslipParams) -> np.ndarray:
    """Crouched rest in world x (foot midpoint at x = 0): CoM at the crouch leg length and
    angle, at rest; theta at crouch."""
    p = params
    r, b = p.leg_length_crouch_m, p.leg_angle_crouch_rad
    return np.array([r * math.sin(b), r * math.cos(b), 0.0, 0.0, p.flywheel_angle_crouch_rad, 0.0])


def controls_for(
    params: FslipParams,
    settings: PlannerSettings,
    states: np.ndarray,
    acc_xz: np.ndarray,
    cop: float,
) -> np.ndarray:
    """Rest lengths that give the leg force closest to a wanted CoM acceleration (tau = 0)."""
    p, k = params, settings.spring_stiffness_n_m
    leg = leg_geometry(states[:, 0] - cop, states[:, 1])
    force = p.mass_kg * (
        acc_xz[:, 0] * leg.sin_beta + (acc_xz[:, 1] + p.gravity_m_s2) * leg.cos_beta
    )
    force = np.clip(force, 0.0, p.leg_force_limit_n)
    n = len(states)
    return np.stack([leg.length_m + force / k, np.zeros(n), np.full(n, cop)], axis=-1)


def jump_guess(
    params: FslipParams,
    settings: PlannerSettings,
    grid: StanceGrid,
    height_m: float,
    distance_m: float,
) -> StanceGuess:
    """From the crouched rest, a quadratic push-off to the take-off of a flight to the
    target (apex ``z_stand + h``, landing foot ``d`` ahead)."""
    p = params
    start = crouched_rest_state(params)
    foot = float(np.clip(start[0] + math.copysign(0.05, distance_m), *foot_range_m(p, settings)))
    x0 = start.copy()
    x0[0] -= foot  # relative to the foot (CoP); back to world below
    r_e, T = p.leg_length_extended_m, grid.duration_s
    apex = p.com_height_standing_m + height_m
    land_x = start[0] + distance_m - foot
    fl = solve_flight((x0[0], r_e), apex, land_x, r_e, p.gravity_m_s2)
    push = min(2.0 * (r_e - x0[1]) / max(fl.vz_m_s, 0.1), 0.9 * T)
    x_tf = float(np.clip(x0[0] + 0.5 * fl.vx_m_s * push, -0.3 * r_e, 0.3 * r_e))
    z_tf = math.sqrt(r_e**2 - x_tf**2)
    fl = solve_flight((x_tf, z_tf), apex, land_x, r_e, p.gravity_m_s2)
    push = min(2.0 * (z_tf - x0[1]) / max(fl.vz_m_s, 0.1), 0.9 * T)
    t = np.linspace(0.0, T, grid.knots)
    s = np.clip(t - (T - push), 0.0, None)
    on = (s > 0).astype(float)
    states = np.zeros((grid.knots, NX))
    acc = np.zeros((grid.knots, 2))
    for j, (a, b) in enumerate(((x0[0], x_tf), (x0[1], z_tf))):
        states[:, j] = a + (b - a) * (s / push) ** 2
        states[:, 2 + j] = 2.0 * (b - a) * s / push**2
        acc[:, j] = on * 2.0 * (b - a) / push**2
    states[:, 4] = x0[4]
    states[:, 0] += foot
    extras = np.array([fl.vx_m_s, fl.vz_m_s, fl.duration_s, fl.touchdown_height_m, r_e])
    extras = extras[: len(grid.extra_names)]
    return StanceGuess(states, controls_for(p, settings, states, acc, foot), extras)


def landing_guess(
    params: FslipParams, settings: PlannerSettings, grid: StanceGrid, start: np.ndarray
) -> StanceGuess:
    """From the touch-down state ``start``, a cubic braking to the rest above the feet in
    0.6 T, the flywheel slowed to a stop alike."""
    p, T = params, grid.duration_s
    t = np.linspace(0.0, T, grid.knots)
    brake = 0.6 * T
    s = np.clip(t / brake, 0.0, 1.0)
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    d00, d10, d01 = (
        (6 * s**2 - 6 * s) / brake,
        (3 * s**2 - 4 * s + 1),
        (-6 * s**2 + 6 * s) / brake,
    )
    dd00, dd10 = (12 * s - 6) / brake**2, (6 * s - 4) / brake
    dd01 = (-12 * s + 6) / brake**2
    states = np.zeros((grid.knots, NX))
    acc = np.zeros((grid.knots, 2))
    for j, end in enumerate((0.0, p.com_height_standing_m)):
        q0, v0 = start[j], start[2 + j]
        states[:, j] = h00 * q0 + h10 * brake * v0 + h01 * end
        states[:, 2 + j] = d00 * q0 + d10 * v0 + d01 * end
        acc[:, j] = np.where(s < 1.0, dd00 * q0 + dd10 * v0 + dd01 * end, 0.0)
    states[:, 5] = start[5] * (1.0 - s)
    states[:, 4] = start[4] + start[5] * brake * (s - 0.5 * s * s)
    states[:, 4] = np.clip(states[:, 4], p.flywheel_angle_lower_rad, p.flywheel_angle_upper_rad)
    return StanceGuess(states, controls_for(p, settings, states, acc, 0.0), np.zeros(0))


def rebound_guess(
    params: FslipParams,
    settings: PlannerSettings,
    grid: StanceGrid,
    x0: np.ndarray,
    height_m: float,
    distance_m: float,
) -> StanceGuess:
    """A rebound from the touch-down state: the CoM follows a cubic from (x0, v0) to the
    take-off of a ballistic flight to the target (velocity matched at both ends)."""
    p, T = params, grid.duration_s
    r_e = p.leg_length_extended_m
    apex = p.com_height_standing_m + height_m
    x_tf = float(np.clip(-x0[0], -0.3 * r_e, 0.3 * r_e))  # mirror of the touch-down
    z_tf = math.sqrt(r_e**2 - x_tf**2)
    fl = solve_flight((x_tf, z_tf), apex, distance_m, r_e, p.gravity_m_s2)
    t = np.linspace(0.0, T, grid.knots)
    s = t / T
    h00, h10, h01, h11 = (
        2 * s**3 - 3 * s**2 + 1,
        s**3 - 2 * s**2 + s,
        -2 * s**3 + 3 * s**2,
        s**3 - s**2,
    )
    d00, d10, d01, d11 = (
        6 * s**2 - 6 * s,
        3 * s**2 - 4 * s + 1,
        -6 * s**2 + 6 * s,
        3 * s**2 - 2 * s,
    )
    a00, a10, a01, a11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
    states = np.zeros((grid.knots, NX))
    acc = np.zeros((grid.knots, 2))
    for j, (a, va, b, vb) in enumerate(
        ((x0[0], x0[2], x_tf, fl.vx_m_s), (x0[1], x0[3], z_tf, fl.vz_m_s))
    ):
        states[:, j] = h00 * a + h10 * T * va + h01 * b + h11 * T * vb
        states[:, 2 + j] = (d00 * a + d10 * T * va + d01 * b + d11 * T * vb) / T
        acc[:, j] = (a00 * a + a10 * T * va + a01 * b + a11 * T * vb) / T**2
    states[:, 4] = np.clip(
        x0[4] + x0[5] * t, p.flywheel_angle_lower_rad, p.flywheel_angle_upper_rad
    )
    states[:, 5] = x0[5]
    extras = np.array([fl.vx_m_s, fl.vz_m_s, fl.duration_s, fl.touchdown_height_m, r_e])
    extras = extras[: len(grid.extra_names)]
    return StanceGuess(states, controls_for(p, settings, states, acc, 0.0), extras)
