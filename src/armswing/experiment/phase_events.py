"""What ends each phase (paper sec. V): the checks that decide an event from the simulation
and the actions that follow it, the functions the exits of
:data:`armswing.experiment.phases.PHASES` name.

A check ``(ctx, loop, t_s, contacts) -> float | None`` returns the event's time once it has
happened by this tick (a take-off's and a rest's: the start of the stretch that confirmed
it), else None. An action ``(run, loop, event_s, t_s) -> str | None`` does what the event
brings (re-times the plan, schedules a push, calls the run's hooks) and may choose the
phase that follows (None: the exit's own).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from armswing.experiment.phase_context import LoopState, PhaseContext, RunActions
from armswing.experiment.tick_log import torso_tilt_rad
from armswing.robot.info import ANGULAR_ROWS

FELL_TILT_RAD = 1.0  # torso tilt beyond which the robot has fallen
FELL_COM_FRACTION = 0.5  # CoM below this fraction of its standing height: fallen
_COS_FELL_TILT_CLEAR = math.cos(FELL_TILT_RAD) + 1e-9
"""A torso z axis whose vertical component exceeds this is tilted less than FELL_TILT_RAD
whatever the arccos' rounding (the fall check's shortcut; it decides as the full check)."""

EventCheck = Callable[[PhaseContext, LoopState, float, tuple[bool, bool]], "float | None"]
EventAction = Callable[[RunActions, LoopState, float, float], "str | None"]


def at_rest(
    com_velocity_m_s: np.ndarray,
    angular_momentum_n_m_s: np.ndarray,
    speed_threshold_m_per_s: float,
    momentum_threshold_n_m_s: float,
) -> bool:
    """Whether one tick is still: each of the CoM velocity's three components below
    ``speed_threshold_m_per_s`` and each of the centroidal angular momentum's three below
    ``momentum_threshold_n_m_s``, in absolute value."""
    # Each component below its threshold: max(|x|) < threshold, NaN never still (plain
    # loops: this runs every landing tick, where generators cost more than the tests).
    for x in np.asarray(com_velocity_m_s).tolist():
        if not abs(x) < speed_threshold_m_per_s:
            return False
    for x in np.asarray(angular_momentum_n_m_s).tolist():
        if not abs(x) < momentum_threshold_n_m_s:
            return False
    return True


def _half_tick(ctx: PhaseContext) -> float:
    return 0.5 * ctx.config.control_dt_s


# ------------------------------------------------------------------------ the checks
def stand_done(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """``stand_s`` elapsed."""
    return t_s if t_s >= ctx.config.stand_s - _half_tick(ctx) else None


def crouch_done(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """``stand_s + crouch_s`` elapsed."""
    cfg = ctx.config
    return t_s if t_s >= cfg.stand_s + cfg.crouch_s - _half_tick(ctx) else None


def settle_done(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """``stand_s + crouch_s + settle_s`` elapsed: the push-off begins."""
    return t_s if t_s >= ctx.t_jump_s - _half_tick(ctx) else None


def took_off(
    ctx: PhaseContext, loop: LoopState, t_s: float, contacts: tuple[bool, bool]
) -> float | None:
    """The take-off (debounced): the first tick of a stretch of ``takeoff_debounce_s`` with
    no foot in contact in the second half of the planned push-off, the CoM not sinking.

    A sole that loses the ground while the CoM still moves down (a plan's countermovement
    pressing the soles lightly, tracked with an error) has not taken off: the push-off
    goes on, and a push-off that never lifts ends by :func:`no_takeoff`."""
    lifted = (
        not any(contacts)
        and t_s - ctx.t_jump_s > 0.5 * ctx.plan.takeoff_s
        and ctx.state.com_velocity_in_world_m_s[2] >= 0.0
    )
    if not lifted:
        loop.airborne_since_s = None
    elif loop.airborne_since_s is None:
        loop.airborne_since_s = t_s
        loop.airborne_row = loop.log.n
    since = loop.airborne_since_s
    return since if since is not None and t_s - since >= ctx.config.takeoff_debounce_s else None


def no_takeoff(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """Still in contact ``takeoff_guard_s`` after the planned take-off."""
    late = t_s - ctx.t_jump_s > ctx.plan.takeoff_s + ctx.config.takeoff_guard_s
    return t_s if late else None


def touched_down(
    ctx: PhaseContext, loop: LoopState, t_s: float, contacts: tuple[bool, bool]
) -> float | None:
    """A foot in contact, ``touchdown_min_flight_s`` or more after the take-off."""
    landed = any(contacts) and t_s - ctx.t_takeoff_s >= ctx.config.touchdown_min_flight_s
    return t_s if landed else None


def rested(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """The start of a rest that has held ``rest_dwell_s``: every component at rest,
    ``max(|vx|, |vy|, |vz|) < rest_speed_m_per_s`` (the CoM velocity) and
    ``max(|h_roll|, |h_pitch|, |h_yaw|) < rest_momentum_n_m_s`` (the centroidal angular
    momentum), per component so that the sagittal rest (vx, vz, pitch) is part of it."""
    cfg = ctx.config
    still = at_rest(
        ctx.state.com_velocity_in_world_m_s,
        ctx.state.centroidal_momentum[ANGULAR_ROWS],
        cfg.rest_speed_m_per_s,
        cfg.rest_momentum_n_m_s,
    )
    since = loop.rest_since_s
    loop.rest_since_s = since = (since if since is not None else t_s) if still else None
    return since if since is not None and t_s - since >= cfg.rest_dwell_s else None


def recorded_after_rest(
    ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any
) -> float | None:
    """``rest_dwell_s + record_after_rest_s`` after the start of the rest."""
    rest = loop.switches["rest"]
    assert rest is not None  # recorded on entering the rest
    cfg = ctx.config
    return t_s if t_s - rest >= cfg.rest_dwell_s + cfg.record_after_rest_s else None


def landing_timed_out(
    ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any
) -> float | None:
    """``timeout_after_touchdown_s`` after the touch-down, not at rest."""
    late = t_s - ctx.t_touchdown_s > ctx.config.timeout_after_touchdown_s
    return t_s if late else None


def fall_record(ctx: PhaseContext, t_s: float, phase_label: str) -> dict[str, Any] | None:
    """The fall's record (run.json ``result.fall``) if the robot has fallen, else None."""
    cfg, state = ctx.config, ctx.state
    com_height = state.com_position_in_world_m[2] - cfg.ground_height_m
    lowest_m = FELL_COM_FRACTION * (ctx.standing_com_m[2] - cfg.ground_height_m)
    cos_tilt = state.frame_rotation_to_world(state.robot.torso_frame_id)[2, 2]
    if cos_tilt > _COS_FELL_TILT_CLEAR and com_height >= lowest_m:
        return None  # clearly upright and high: the checks below would find neither
    tilt = torso_tilt_rad(state)
    if not (tilt > FELL_TILT_RAD or com_height < lowest_m):
        return None
    return {
        "time_s": t_s,
        "phase": phase_label,
        "torso_tilt_rad": tilt,
        "com_height_m": float(com_height),
        "reason": (
            f"torso tilt {tilt:.2f} rad > {FELL_TILT_RAD} rad"
            if tilt > FELL_TILT_RAD
            else f"CoM height {com_height:.3f} m below {FELL_COM_FRACTION} of standing"
        ),
    }


def fell(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """Torso tilted or CoM sunk beyond the fall thresholds (the record kept in the loop)."""
    loop.fall = fall_record(ctx, t_s, loop.phase_label)
    return t_s if loop.fall is not None else None


def out_of_time(ctx: PhaseContext, loop: LoopState, t_s: float, contacts: Any) -> float | None:
    """The run's simulated time (or its log's capacity) is spent."""
    over = t_s > loop.time_limit_s or loop.tick + 1 >= loop.capacity
    return t_s if over else None


# ----------------------------------------------------------------------- the actions
def start_push_off(run: RunActions, loop: LoopState, event_s: float, t_s: float) -> str | None:
    """The push-off's plan starts now."""
    run.ctx.begin_push_off(t_s)
    return None


def start_flight(run: RunActions, loop: LoopState, event_s: float, t_s: float) -> str | None:
    """The flight began at the airborne stretch's start: its rows are the flight's; at the
    first take-off (of a series) a push at take-off is set and the floor steps; then the
    run's take-off hook (a series replans)."""
    ctx, push = run.ctx, ctx_push(run)
    ctx.begin_flight(event_s, t_s)
    loop.log.relabel("phase", loop.airborne_row, loop.log.n, "flight")
    if loop.switches["flight"] is None:  # the first take-off (of a series)
        if push.enabled and push.at == "takeoff":
            run.schedule_push(event_s, t_s, loop.events)
        cfg = ctx.config
        if cfg.landing_step_m != 0.0:
            run.set_ground_height(cfg.ground_height_m + cfg.landing_step_m)
    run.on_takeoff(event_s, loop.events)
    return None


def land_without_flight(run: RunActions, loop: LoopState, event_s: float, t_s: float) -> str | None:
    """No take-off: the event is logged and the landing controller takes over."""
    loop.events.append(
        {
            "time_s": t_s,
            "kind": "no_takeoff",
            "message": "still in contact after the planned take-off",
        }
    )
    run.ctx.begin_landing(t_s)
    return None


def touch_down(run: RunActions, loop: LoopState, event_s: float, t_s: float) -> str | None:
    """The run's touch-down hook chooses what follows (the landing, or a series' rebound);
    a push at touch-down is set at the first."""
    after = run.on_touchdown(t_s, loop.events)
    push = ctx_push(run)
    if push.enabled and push.at == "touchdown" and not loop.touched_down:
        run.schedule_push(t_s, t_s, loop.events)
    loop.touched_down = True
    return after


def ctx_push(run: RunActions) -> Any:
    """The run's configured push (:class:`~armswing.experiment.perturbations.PushEvent`)."""
    return run.ctx.config.perturbation.push


__all__ = [
    "FELL_COM_FRACTION",
    "FELL_TILT_RAD",
    "EventAction",
    "EventCheck",
    "at_rest",
    "crouch_done",
    "fall_record",
    "fell",
    "land_without_flight",
    "landing_timed_out",
    "no_takeoff",
    "out_of_time",
    "recorded_after_rest",
    "rested",
    "settle_done",
    "stand_done",
    "start_flight",
    "start_push_off",
    "took_off",
    "touch_down",
    "touched_down",
]
