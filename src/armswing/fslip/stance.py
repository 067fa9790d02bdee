"""One stance phase solved: what the planner asks of the transcription, and its answer.

The planner (:mod:`armswing.fslip.planner`) asks once per stance phase, with a
:class:`StanceRequest`: the phase and mode, the state it starts from, AS or NAS, the
target's parameters, a first guess and a warm start. :func:`solve_stance` turns it into
the program's bounds (the state box with eq. 8 on thetad and eq. 9 on tau, the CoP within
the soles, the start state fixed; the take-off variables of a phase that ends in a
take-off; the static rest of eqs. 14-16 at the end of a landing), solves the
:class:`~armswing.fslip.transcription.StanceNlp` of that phase and returns a
:class:`StanceSolution`: the knots' states and controls, the extras, the solver's result.
The planner reads no index of the NLP's variable vector; a guess sees only the knots
(:class:`StanceGrid`) and returns arrays (:class:`StanceGuess`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from armswing.fslip.model import NX
from armswing.fslip.params import FslipParams, PlannerSettings
from armswing.fslip.transcription import NlpResult, StanceNlp, StancePhase, stance_nlp

SPEED_BOUND_M_S = 20.0  # box bound on CoM velocities in the NLP (far from any active value)
MAX_FLIGHT_S = 3.0


@dataclass(frozen=True)
class StanceGrid:
    """The knots of a stance phase's program, as a first guess needs them.

    Attributes:
        knots: N, equally spaced over the phase.
        duration_s: The phase's duration T [s].
        extra_names: The program's variables besides the knots' (the take-off's, in order).
    """

    knots: int
    duration_s: float
    extra_names: tuple[str, ...]


@dataclass(frozen=True)
class StanceGuess:
    """A first guess of a stance phase: states (N, 6) ``(x, z, xd, zd, theta, thetad)``,
    controls (N, 3) ``(r0, tau, x_cop)`` and the extras (one per ``extra_names``)."""

    states: np.ndarray
    controls: np.ndarray
    extras: np.ndarray


@dataclass(frozen=True)
class StanceRequest:
    """One stance phase asked of the transcription.

    Attributes:
        phase: Which program (jumping, a series' rebound, landing).
        speed_limited: With the legs' speed limits as constraints (and the take-off leg
            length free), or without.
        start_state: (6,) ``(x, z, xd, zd, theta, thetad)`` at the phase's start, in the
            phase frame (world for the jumping phase, the stance feet's midpoint else).
        arm_swing: AS (flywheel torque within eq. 9) or NAS (tau = 0).
        parameters: The program's parameters: ``(h, d, x0_world)`` of a phase that ends in
            a take-off, ``(0,)`` for a landing.
        guess: The first guess on the program's knots.
        warm: A previous solve's ``raw`` vectors of the same program (None: cold).
    """

    phase: StancePhase
    speed_limited: bool
    start_state: np.ndarray
    arm_swing: bool
    parameters: np.ndarray
    guess: Callable[[StanceGrid], StanceGuess]
    warm: dict[str, np.ndarray] | None = None


@dataclass(frozen=True)
class StanceSolution:
    """The transcription's answer to a :class:`StanceRequest`.

    Attributes:
        grid: The program's knots.
        states: (N, 6) at the knots; controls: (N, 3); extras: the take-off variables.
        result: The solver's result (cost, status, violation, the warm-start vectors).
        wall_s: Wall time of the solve [s].
        speed_violation: Largest violation of the legs' speed rows (0: within), whether
            or not the program had them as constraints.
        speed_limited: Whether the program had them (a robot without limits has none).
    """

    grid: StanceGrid
    states: np.ndarray
    controls: np.ndarray
    extras: np.ndarray
    result: NlpResult
    wall_s: float
    speed_violation: float
    speed_limited: bool


def foot_range_m(params: FslipParams, settings: PlannerSettings) -> tuple[float, float]:
    """Where the foot (centre of pressure) may lie relative to the feet's midpoint, x [m]."""
    margin = settings.sole_margin_m
    lo, hi = params.sole_x_min_m + margin, params.sole_x_max_m - margin
    return (lo, hi) if lo <= hi else (0.0, 0.0)


def stance_grid(nlp: StanceNlp) -> StanceGrid:
    """The knots of ``nlp``."""
    return StanceGrid(nlp.knots, nlp.duration_s, tuple(nlp.extra_names))


def _state_box(
    nlp: StanceNlp, params: FslipParams, settings: PlannerSettings, arm_swing: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Variable bounds of a stance phase: eq. (8) on thetad, eq. (9) on tau (0 for NAS),
    the flywheel angle range, the CoP within the soles."""
    p, r_e = params, params.leg_length_extended_m
    lo_state = [
        -np.inf,
        0.0,
        -SPEED_BOUND_M_S,
        -SPEED_BOUND_M_S,
        p.flywheel_angle_lower_rad,
        -p.flywheel_rate_limit_rad_s,
    ]
    hi_state = [
        np.inf,
        r_e,
        SPEED_BOUND_M_S,
        SPEED_BOUND_M_S,
        p.flywheel_angle_upper_rad,
        p.flywheel_rate_limit_rad_s,
    ]
    tau = p.flywheel_torque_limit_nm if arm_swing else 0.0  # NAS: the flywheel is locked
    cop_lo, cop_hi = foot_range_m(params, settings)
    lbx = np.concatenate(
        [np.tile(lo_state, nlp.knots), np.tile([-np.inf, -tau, cop_lo], nlp.knots)]
    )
    ubx = np.concatenate([np.tile(hi_state, nlp.knots), np.tile([np.inf, tau, cop_hi], nlp.knots)])
    return lbx, ubx


def stance_bounds(
    nlp: StanceNlp, params: FslipParams, settings: PlannerSettings, request: StanceRequest
) -> tuple[np.ndarray, np.ndarray]:
    """``(lbx, ubx)`` of the request's program (physical units): the state box, the start
    fixed, then the take-off variables' bounds (a phase ending in a take-off) or the rest
    of eqs. (14)-(16) at the last knot (a landing)."""
    lbx, ubx = _state_box(nlp, params, settings, request.arm_swing)
    lbx[:NX], ubx[:NX] = request.start_state, request.start_state
    r_c, r_e = params.leg_length_crouch_m, params.leg_length_extended_m
    if request.phase.ends_in_takeoff:
        n_extra = len(nlp.extra_names)
        lbx = np.concatenate([lbx, [-SPEED_BOUND_M_S, 0.0, 0.0, 0.05 * r_e, r_c][:n_extra]])
        ubx = np.concatenate(
            [ubx, [SPEED_BOUND_M_S, SPEED_BOUND_M_S, MAX_FLIGHT_S, r_e, r_e][:n_extra]]
        )
        return lbx, ubx
    last = (nlp.knots - 1) * NX
    final_lo = [0.0, params.com_height_standing_m, 0.0, 0.0, params.flywheel_angle_lower_rad, 0.0]
    final_hi = [0.0, params.com_height_standing_m, 0.0, 0.0, params.flywheel_angle_upper_rad, 0.0]
    # eq. (14): z_N = z^d; eq. (15): zd_N = x_N = xd_N = thetad_N = 0
    lbx[last : last + NX], ubx[last : last + NX] = final_lo, final_hi
    tau_last = nlp.control_index(nlp.knots - 1, 1)
    cop_last = nlp.control_index(nlp.knots - 1, 2)
    lbx[tau_last] = ubx[tau_last] = 0.0  # rest: no flywheel torque
    lbx[cop_last] = ubx[cop_last] = 0.0  # rest: CoP under the CoM, at the feet's midpoint
    return lbx, ubx


def solve_stance(
    params: FslipParams, settings: PlannerSettings, request: StanceRequest
) -> StanceSolution:
    """Solve the stance phase of ``request`` (its program built once and cached,
    :func:`~armswing.fslip.transcription.stance_nlp`); the caller judges the result's
    ``max_violation``."""
    nlp = stance_nlp(request.phase, params, settings, request.speed_limited)
    lbx, ubx = stance_bounds(nlp, params, settings, request)
    grid = stance_grid(nlp)
    guess = request.guess(grid)
    w0 = nlp.pack(guess.states, guess.controls, guess.extras)
    start = time.perf_counter()
    result = nlp.solve(w0, lbx, ubx, request.parameters, request.warm)
    wall_s = time.perf_counter() - start
    states, controls, extras = nlp.split(result.w)
    return StanceSolution(
        grid=grid,
        states=states,
        controls=controls,
        extras=extras,
        result=result,
        wall_s=wall_s,
        speed_violation=nlp.speed_violation(result.w, request.parameters),
        speed_limited=nlp.speed_limited,
    )


def build_solvers(
    phases: tuple[StancePhase, ...], params: FslipParams, settings: PlannerSettings
) -> None:
    """Build the programs of ``phases`` and their cold and warm solvers now (otherwise done
    on the first solve)."""
    for phase in phases:
        nlp = stance_nlp(phase, params, settings)
        nlp.solver(False)
        nlp.solver(True)
