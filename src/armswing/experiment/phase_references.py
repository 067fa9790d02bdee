"""Each phase's references and the feet its QP holds (paper sec. IV), from the plan placed
where the robot is: the functions the records of :data:`armswing.experiment.phases.PHASES`
name.

The plan (:class:`~armswing.planning.interface.JumpPlan`, any planner's) is sampled at the
phase's plan time, re-timed from the moment the phase really began, and placed where the
feet really are (:class:`~armswing.experiment.phase_context.PhaseContext`):

- CoM (push-off, landing): ``p_com = (x_plan + dx, y_0 + y_plan, z_plan + dz)`` with
  ``(dx, dz)`` the measured foot midpoint minus the plan's at the phase's start, so a late
  or early touch-down, or one on a raised floor, is tracked from where the feet really are;
  past the planned take-off with the feet still down, the planned flight's ballistic CoM.
- Feet (flight): each sole at the plan's foot minus CoM, plus its lateral offset at the crouch.
- Arms: the swing joints at the plan's swing angle (``arm_reference_rad``) when the planned
  flywheel is tracked; the joints between the crouch and extended postures by the legs'
  extension, or the plan's posture where it gives all joints.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from armswing.experiment.phase_context import PhaseContext, TickReferences
from armswing.experiment.references import arm_reference_rad, blend_reference, posture_blend_rad
from armswing.planning import StanceSample
from armswing.planning.interface import FlightSample, WholeBodyExtras
from armswing.wbc import PointReference, References


def placed_point(point: PointReference, offset_xz: np.ndarray, y_m: float) -> PointReference:
    """A plan-frame point moved by ``offset_xz`` (dx, dz) and to the lateral ``y_m``."""
    dx, dz = offset_xz.tolist()
    x, y, z = point.position_m.tolist()
    return PointReference(
        np.array([x + dx, y_m + y, z + dz]), point.velocity_m_s, point.acceleration_m_s2
    )


def placed_feet(
    feet_from_com: tuple[PointReference, PointReference], lateral_offsets_m: tuple[float, float]
) -> tuple[PointReference, PointReference]:
    """The plan's (left, right) soles from the CoM, each at its lateral offset [m]."""
    left, right = (
        PointReference(
            np.array([f.position_m[0], y + f.position_m[1], f.position_m[2]]),
            f.velocity_m_s,
            f.acceleration_m_s2,
        )
        for f, y in zip(feet_from_com, lateral_offsets_m, strict=True)
    )
    return left, right


def _stance_references(
    ctx: PhaseContext,
    sample: StanceSample,
    com: PointReference,
    posture: np.ndarray,
    tracks: bool,
    rebound: bool = False,
) -> TickReferences:
    """A stance's references: the CoM, the posture (with AS, the arms at the swing angle
    when the profile ``tracks`` the planned flywheel, and again in a series' ``rebound``,
    whose arms follow the plan), the pitch momentum and its rate."""
    theta = sample.swing_angle_rad
    p = ctx.postures
    if ctx.config.arm_swing:
        for turn in (tracks, rebound):
            if turn:
                posture = arm_reference_rad(posture, p.swing_mask, theta, p.swing_sign)
    extras = sample.extras
    refs = References(
        com=com,
        posture_rad=posture,
        pitch_momentum_rate_nm=sample.pitch_momentum_rate_nm,
        pitch_momentum_nms=sample.pitch_momentum_nms,
    )
    return TickReferences(with_whole_body(refs, extras), theta, sample.pitch_momentum_nms)


def with_whole_body(refs: References, extras: WholeBodyExtras) -> References:
    """``refs`` with a whole-body plan's extras: the joints' velocities and the centroidal
    angular momentum with its rate (rows 3-5 of the plan's centroidal momentum); ``refs``
    itself from a plan without them (the F-SLIP plan's)."""
    if extras.centroidal_momentum is None:
        return refs
    rate = extras.centroidal_momentum_rate
    return replace(
        refs,
        joint_velocity_rad_s=extras.joint_velocity_rad_s,
        angular_momentum_nms=np.asarray(extras.centroidal_momentum)[3:],
        angular_momentum_rate_nm=None if rate is None else np.asarray(rate)[3:],
    )


def stand_references(ctx: PhaseContext, t_s: float) -> TickReferences:
    """Standing: the CoM held where it was at the reset, the standing posture (the same
    every tick: made once, :meth:`PhaseContext.held`)."""
    return ctx.held(
        "stand",
        (ctx.hold_com, ctx.postures),
        lambda: TickReferences(References(com=ctx.hold_com, posture_rad=ctx.postures.standing_rad)),
    )


def crouch_references(ctx: PhaseContext, t_s: float) -> TickReferences:
    """The crouch (and the settle, its end held): a quintic from the standing CoM to the
    plan's crouch, the joints from standing to crouched. From the crouch's end on (the
    blend's fraction clipped to 1) they are the same every tick: made once."""
    cfg = ctx.config
    t = t_s - cfg.stand_s
    if cfg.crouch_s > 0 and t / cfg.crouch_s >= 1.0:
        return ctx.held(
            "crouch_end",
            (ctx.hold_com, ctx.crouch_com_m, ctx.postures),
            lambda: _crouch_references_at(ctx, t),
        )
    return _crouch_references_at(ctx, t)


def _crouch_references_at(ctx: PhaseContext, t: float) -> TickReferences:
    """The crouch's references ``t`` [s] into it."""
    cfg = ctx.config
    com = blend_reference(ctx.hold_com.position_m, ctx.crouch_com_m, t, cfg.crouch_s)
    fraction = t / cfg.crouch_s if cfg.crouch_s > 0 else 1.0
    posture = posture_blend_rad(ctx.postures.standing_rad, ctx.postures.crouch_rad, fraction)
    return TickReferences(References(com=com, posture_rad=posture))


def push_off_references(ctx: PhaseContext, t_s: float) -> TickReferences:
    """The push-off: the plan's CoM placed at the feet (past the planned take-off, beyond
    the tick that reaches it, the flight's ballistic CoM), the joints between crouched and
    extended, the arms at the swing angle when tracked (and in a series' rebound)."""
    plan = ctx.plan
    t_plan = t_s - ctx.t_jump_s
    sample = plan.push_off(t_plan)
    com = sample.com
    if t_plan > plan.takeoff_s + 0.5 * ctx.config.control_dt_s:
        com = plan.flight(t_plan).com
    com = placed_point(com, ctx.jump_offset_m, ctx.com_y_m)
    posture = sample.extras.posture_rad
    if posture is None:
        posture = posture_blend_rad(
            ctx.postures.crouch_rad, ctx.postures.extended_rad, sample.leg_extension
        )
    tracks = ctx.profile.flywheel_tracking_jumping
    return _stance_references(ctx, sample, com, posture, tracks, rebound=ctx.rebound)


def time_scaled(sample: FlightSample, k: float) -> FlightSample:
    """A flight sample of a plan run at ``k`` times its speed: the feet's velocities times
    ``k`` and accelerations times ``k^2``, the joints' velocities times ``k``."""
    feet = tuple(
        PointReference(f.position_m, k * f.velocity_m_s, k * k * f.acceleration_m_s2)
        for f in sample.feet_from_com
    )
    extras = sample.extras
    if extras.joint_velocity_rad_s is not None:
        extras = replace(extras, joint_velocity_rad_s=k * extras.joint_velocity_rad_s)
    return replace(sample, feet_from_com=feet, extras=extras)  # type: ignore[arg-type]


def flight_references(ctx: PhaseContext, t_s: float) -> TickReferences:
    """The flight: both soles from the CoM as planned, at their lateral offsets; the
    extended posture (or the plan's). The plan's time runs at the context's
    ``flight_time_scale`` (1 but for a plan that gives every joint)."""
    k = ctx.flight_time_scale
    t_plan = ctx.plan.takeoff_s + (t_s - ctx.t_takeoff_s) * k
    sample = ctx.plan.flight(t_plan)
    if k != 1.0:
        sample = time_scaled(sample, k)
    feet = placed_feet(sample.feet_from_com, ctx.feet_y_from_com_m)
    posture = sample.extras.posture_rad
    posture = ctx.postures.extended_rad if posture is None else posture
    refs = References(feet=feet, posture_rad=posture)
    return TickReferences(with_whole_body(refs, sample.extras))


def landing_references(ctx: PhaseContext, t_s: float) -> TickReferences:
    """The landing (and the rest): the plan's CoM placed at the landing feet, the standing
    posture (or the plan's), the arms at the swing angle when tracked. A plan that gives
    the same sample again (the F-SLIP plan past its landing's end) gives the references
    made from it again (:meth:`PhaseContext.held`)."""
    t_plan = ctx.plan.touchdown_s + (t_s - ctx.t_touchdown_s)
    sample = ctx.plan.landing(t_plan)
    return ctx.held(
        "landing",
        (sample, ctx.landing_offset_m, ctx.com_y_m, ctx.postures),
        lambda: _landing_references_of(ctx, sample),
    )


def _landing_references_of(ctx: PhaseContext, sample: StanceSample) -> TickReferences:
    """The landing's references from the plan's sample."""
    com = placed_point(sample.com, ctx.landing_offset_m, ctx.com_y_m)
    posture = sample.extras.posture_rad
    posture = ctx.postures.standing_rad if posture is None else posture
    return _stance_references(ctx, sample, com, posture, ctx.profile.flywheel_tracking_landing)


# ------------------------------------------------------------- the feet the QP holds
def planted_contacts(
    ctx: PhaseContext, t_s: float, measured: tuple[bool, bool]
) -> tuple[bool, bool]:
    """Standing and crouching: both feet held."""
    return (True, True)


def push_off_contacts(
    ctx: PhaseContext, t_s: float, measured: tuple[bool, bool]
) -> tuple[bool, bool]:
    """The push-off: both feet held (a contact lost for a tick or two is MuJoCo's soft
    contact, not a lift-off; the take-off releases them, :func:`push_off_may_release`).
    Once the QP has released the feet they stay released until the phase ends: a stance QP
    that is barely feasible again must not plant feet already leaving (docs/paper-notes.md,
    "Take-off: the release holds"). A rebound's stance holds the measured contacts until
    both feet are down, then both."""
    if not ctx.planted:
        if all(measured):
            ctx.planted = True
        else:
            return (bool(measured[0]), bool(measured[1]))
    if ctx.feet_released:
        return (False, False)
    return (True, True)


def no_contacts(ctx: PhaseContext, t_s: float, measured: tuple[bool, bool]) -> tuple[bool, bool]:
    """The flight: no foot held."""
    return (False, False)


def landing_contacts(
    ctx: PhaseContext, t_s: float, measured: tuple[bool, bool]
) -> tuple[bool, bool]:
    """The landing: the measured contacts until both feet have been down together, then
    both (a foot that lifts for a while is pressed back down rather than let go:
    docs/paper-notes.md, "Landing: both feet held once down")."""
    if not ctx.feet_down and all(measured):
        ctx.feet_down = True
    if ctx.feet_down:
        return (True, True)
    return (bool(measured[0]), bool(measured[1]))


def push_off_may_release(ctx: PhaseContext, t_s: float) -> bool:
    """Whether the QP may release the feet when none keeps them planted: in the second
    half of the planned push-off, where an infeasible stance QP means that the feet cannot
    stay on the ground with non-negative normal forces within the torque limits, which is
    the take-off (docs/paper-notes.md, "Take-off")."""
    return t_s - ctx.t_jump_s > 0.5 * ctx.plan.takeoff_s


def never_release(ctx: PhaseContext, t_s: float) -> bool:
    """Outside the push-off the QP never releases the feet."""
    return False


__all__ = [
    "crouch_references",
    "flight_references",
    "landing_contacts",
    "landing_references",
    "never_release",
    "no_contacts",
    "placed_feet",
    "placed_point",
    "planted_contacts",
    "push_off_contacts",
    "push_off_may_release",
    "push_off_references",
    "stand_references",
    "time_scaled",
    "with_whole_body",
]
