"""The pieces of the whole-body program that are data: phases and their contacts, the
objectives, the settings, the named row blocks, and the actuator's torque-speed rows."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

INF = math.inf

PHASES = ("push_flat", "push_toe", "flight", "landing")
CONTACTS: dict[str, tuple[str, ...]] = {
    "push_flat": ("toe", "heel"),
    "push_toe": ("toe",),
    "flight": (),
    "landing": ("toe", "heel"),
}
"""Each phase's contact points with the heel lift (:attr:`WholeBodySettings.heel_lift`);
without it ``push_toe`` keeps both (:func:`phase_contacts`)."""


def phase_contacts(heel_lift: bool) -> dict[str, tuple[str, ...]]:
    """The contact points of each phase: :data:`CONTACTS`, or with ``heel_lift`` False
    both soles flat through the whole push-off (``push_toe`` as ``push_flat``)."""
    if heel_lift:
        return dict(CONTACTS)
    return {**CONTACTS, "push_toe": CONTACTS["push_flat"]}


class Objective(Enum):
    APEX = "apex"
    WORK = "work"
    ENERGY = "energy"


@dataclass(frozen=True)
class WholeBodySettings:
    """Settings of the whole-body program.

    Attributes:
        intervals: Intervals per phase (push_flat, push_toe, flight, landing).
        duration_bounds_s: (lower, upper) duration of each phase [s].
        torque_regularization: ``eps`` on ``sum (tau / tau_peak)^2 dt`` [1/s].
        apex_weight: Weight of the apex [1/m] in the apex objective ``-w apex + ...`` (the
            regularisations stay small beside it).
        acceleration_regularization: ``eps_a`` on ``sum |a|^2 dt`` (``a = dv / dt``): a
            light smoothing of the motion.
        c1, c2: Weights of eq. (11) (the F-SLIP planner's defaults).
        ipopt_tol, ipopt_constr_viol_tol, ipopt_max_iter: IPOPT options.
        constraint_check_tol: Largest row violation accepted as feasible.
        braking_full_torque: The actuator model's braking rule
            (:class:`armswing.robot.actuator.ActuatorConfig`).
        joint_limit_margin_rad: Every joint's planned range is its range less this margin
            at both ends (the controller's joint-limit constraint brakes over a horizon
            before a limit: a plan at the limit cannot be followed).
        knee_bend_min_rad: The knees (the joints named ``*knee*``) stay at least this far
            from straight (angle 0), on the side of their standing angle: a straight knee
            is a singularity of the leg, and the controller loses the push there.
        torque_fraction: The plan's joints keep within this fraction of their torque-speed
            curve (peak and driving sides scaled by it), leaving the controller torque for
            its feedback (the F-SLIP planner keeps its legs within 0.7 of the curve in speed,
            :attr:`armswing.fslip.params.PlannerSettings.joint_speed_fraction`); in (0, 1].
        heel_lift: The heel may lift before take-off (``push_toe`` on the toe alone); False:
            both soles flat until take-off, as the controller holds them in the push-off
            (its contacts are flat soles).
        rest_over_soles: The final rest's CoM above the soles' midpoint (as the F-SLIP
            plan's rest), its CoP mid-sole, and the torso upright (pitch 0, as the landing
            controller's torso-level task holds it); else anywhere the static equilibrium
            allows (a CoP at the toe, a torso leaning 0.3 rad: rests the controller cannot
            hold).
        pitch_bound_rad: The base's pitch, and the torso frame's where a trunk joint turns
            it against the base (iCub's chest), stay within +- this [rad] (the controller's
            push-off bounds the torso frame's pitch:
            :class:`armswing.wbc.config.TorsoBoundGains`).
        rate_regularization: ``eps_r`` on the changes of the controls between consecutive
            intervals of the same contacts, ``sum (|f_{i+1} - f_i|^2 / (m g)^2 +
            |(tau_{i+1} - tau_i) / tau_peak|^2)``: piecewise-constant controls of a
            trapezoidal program may alternate from one interval to the next at little cost
            (forces of 0.3 and 1.8 m g in turn), which a controller cannot follow.
        min_normal_force_fraction: Every interval on the ground (push-off, landing) presses
            the soles with a total normal force of at least this fraction of the weight
            ``m g``: with 0 the optimiser may unload the soles in the push-off (a free fall
            into a deeper crouch), which a controller cannot follow, its feet leaving the
            ground at the first error; >= 0.
        max_force_change_fraction: The contact forces (each point's x and z, in units of
            ``m g``) change by at most this much from one interval to the next of the same
            contacts, and the push-off's first interval's total force by at most this
            much from the weight it stands on (inf: no bound). A controller follows a
            force profile only as fast as its feedback and the contacts can change it; a
            plan at the edge of the feasible set is otherwise bang-bang (the force
            alternating between 0.9 and 6 m g from one interval to the next), which no
            smoothing cost can remove there, since the edge leaves no freedom; > 0.
        max_torque_change_fraction: Each joint's torque changes by at most this fraction of
            its peak torque from one interval to the next of the same contacts (inf: no
            bound; NAS's held arm joints are free of it, their torques follow the body's
            motion): at the edge the torques alternate too, and with them the knot
            velocities (a hip at 4, 0, 9.5, 3 rad/s on consecutive knots), so that the
            joints of the closed loop, which cannot follow, run faster than the plan's
            and lose torque on their torque-speed curve; > 0.

    The defaults are those of a plan the closed loop can track: the push-off at <= 20 ms an
    interval (``push_flat`` 20 over <= 0.4 s, ``push_toe`` 5 over <= 0.1 s), its duration
    near the F-SLIP plan's 0.25 s (0.17 - 0.5 s in all, where a free least-work push-off
    stretches to the bound: ~0.95 s at 0.8 s), a landing of 0.4 - 0.8 s (the F-SLIP
    plan's is 0.6 s). The closed loop plans with more
    (:data:`armswing.planning.wholebody.CLOSED_LOOP_SETTINGS`: flat soles, a centred and
    upright rest, the rate, acceleration and pitch limits); the optimiser's studies keep
    these (the heel may lift). docs/paper-notes.md, "Tracking a whole-body plan in closed
    loop".
    """

    intervals: tuple[int, int, int, int] = (20, 5, 12, 16)
    duration_bounds_s: tuple[tuple[float, float], ...] = (
        (0.15, 0.4),
        (0.02, 0.1),
        (0.05, 1.0),
        (0.4, 0.8),
    )
    joint_limit_margin_rad: float = 0.05
    knee_bend_min_rad: float = 0.2
    torque_fraction: float = 0.7
    heel_lift: bool = True
    rest_over_soles: bool = False
    pitch_bound_rad: float = math.pi / 2
    rate_regularization: float = 0.0
    min_normal_force_fraction: float = 0.0
    max_force_change_fraction: float = math.inf
    max_torque_change_fraction: float = math.inf
    torque_regularization: float = 1e-3
    acceleration_regularization: float = 1e-6
    apex_weight: float = 100.0
    c1: float = 1.0
    c2: float = 5.0e-4
    ipopt_tol: float = 1e-6
    ipopt_constr_viol_tol: float = 1e-8
    ipopt_max_iter: int = 1000
    constraint_check_tol: float = 1e-5
    braking_full_torque: bool = True
    friction: float | None = None
    """Friction coefficient of the cone (None: the robot config's)."""

    def __post_init__(self) -> None:
        names = (
            "joint_limit_margin_rad",
            "knee_bend_min_rad",
            "rate_regularization",
            "min_normal_force_fraction",
        )
        for name in (*names, "pitch_bound_rad"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
                raise ValueError(f"WholeBodySettings.{name} = {value!r} must be a number >= 0")
        for name in ("max_force_change_fraction", "max_torque_change_fraction"):
            change = getattr(self, name)
            if not (isinstance(change, int | float) and change > 0.0):
                raise ValueError(f"WholeBodySettings.{name} = {change!r} must be a number > 0")
        a = self.torque_fraction
        if not (isinstance(a, int | float) and math.isfinite(a) and 0.0 < a <= 1.0):
            raise ValueError(f"WholeBodySettings.torque_fraction = {a!r} must be in (0, 1]")


@dataclass(frozen=True)
class Row:
    """One block of rows of g: what it stands for, its phase, and its knot or interval
    (None: global; -1: the final rest's hold)."""

    label: str
    phase: str | None
    knot: int | None
    start: int
    stop: int


def torque_speed_rows(
    w: Any,
    tau: Any,
    peak: float,
    no_load: float,
    span: float,
    braking_full_torque: bool,
    fraction: float = 1.0,
) -> list[tuple[Any, str]]:
    """The torque-speed curve of :class:`armswing.robot.actuator.ActuatorModel` as linear
    rows ``>= 0`` in ``(w, tau)`` (exact; no ``abs``):

    ``|tau| <= P min(1, (w0 - |w|) / span)`` when braking is limited too, is the hexagon
    ``P -+ tau >= 0``, ``P (w0 -+ w) / span -+ tau >= 0`` (both signs of each);
    with full braking torque only the driving side falls: ``P -+ tau >= 0``,
    ``P (w0 - w) / span - tau >= 0``, ``P (w0 + w) / span + tau >= 0``.
    Rows are divided by ``P`` (O(1)). They equal the model for ``|w| <= w0`` (the
    program bounds the joint speeds there; beyond, the model clips its torque to 0).
    ``fraction`` (``a``) scales the curve: ``|tau| <= a P min(1, (w0 - |w|) / span)``.
    """
    a = fraction
    rows = [
        (a - tau / peak, "torque <= peak"),
        (a + tau / peak, "torque >= -peak"),
        (a * (no_load - w) / span - tau / peak, "torque-speed curve, driving forward"),
        (a * (no_load + w) / span + tau / peak, "torque-speed curve, driving backward"),
    ]
    if not braking_full_torque:
        rows += [
            (a * (no_load + w) / span - tau / peak, "torque-speed curve, braking backward"),
            (a * (no_load - w) / span + tau / peak, "torque-speed curve, braking forward"),
        ]
    return rows


def control_change_rows(
    settings: WholeBodySettings,
    forces: list[Any],
    next_forces: list[Any] | None,
    torques: Any | None,
    next_torques: Any | None,
    first: bool,
    points: tuple[str, ...],
) -> list[tuple[Any, float, float, str]]:
    """The bounds on the controls' changes from one interval to the next
    (:attr:`WholeBodySettings.max_force_change_fraction`, ``max_torque_change_fraction``)
    as ``(expression, lower, upper, label)``: each contact point's force (x, z; in ``m g``)
    of ``points``, then the scaled torques (``tau / tau_peak``); ``next_*`` None where the
    next interval has other contacts. ``first``: the push-off's first interval, whose total
    force is bounded against the standing weight ``(0, 1)`` instead."""
    rows: list[tuple[Any, float, float, str]] = []
    force_change = settings.max_force_change_fraction
    torque_change = settings.max_torque_change_fraction
    if next_forces is not None and math.isfinite(force_change):
        for point, now, nxt in zip(points, forces, next_forces, strict=True):
            label = f"{point} force change to the next interval <= max"
            rows.append((nxt - now, -force_change, force_change, label))
    if next_torques is not None and torques is not None and math.isfinite(torque_change):
        label = "torque change to the next interval <= max (fraction of peak)"
        rows.append((next_torques - torques, -torque_change, torque_change, label))
    if first and math.isfinite(force_change):
        total = forces[0]
        for force in forces[1:]:
            total = total + force
        label = "first push-off force from the standing weight <= max change"
        rows.append((total - np.array([0.0, 1.0]), -force_change, force_change, label))
    return rows
