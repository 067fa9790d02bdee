"""How a run ended, as one status: a failure is never a success.

A run's status (``run.json`` ``result.status``) is the first of these that holds, in
this order of precedence:

1. ``fell``: the torso tilted or the CoM sank beyond the fall thresholds;
2. ``no_takeoff``: the feet were still on the ground ``takeoff_guard_s`` after the
   planned take-off;
3. ``not_at_rest``: the run's time ran out before every component of the CoM velocity and
   of the centroidal angular momentum stayed below its rest threshold for the dwell;
4. ``off_target``: at rest, the CoM landed farther than ``landing_tolerance_m`` from its
   target, the horizontal error ``e = |(x_rest - x_0 - d, y_rest - y_0)|`` (d: the target
   distance of the jump, or the sum of a series' target distances);
5. ``ok``: none of these.

A fall hides the rest and the target (a fallen run has neither), and a run that never
took off is not judged on its rest or distance. The statuses after ``ok`` are failures:
``armswing jump`` and ``armswing hop`` exit with :data:`EXIT_CODES` of them, a sweep's row
carries the status (with ``error`` for a cell that raised), and ``armswing compare``
computes no AS-versus-NAS change from a failed run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

OK = "ok"
FELL = "fell"
NO_TAKEOFF = "no_takeoff"
NOT_AT_REST = "not_at_rest"
OFF_TARGET = "off_target"

RUN_STATUSES = (OK, FELL, NO_TAKEOFF, NOT_AT_REST, OFF_TARGET)
"""The statuses of a run that finished (:func:`run_status`), ``ok`` first."""

EXIT_CODES = {OK: 0, FELL: 3, NO_TAKEOFF: 3, NOT_AT_REST: 4, OFF_TARGET: 5}
"""Exit code of ``armswing jump`` / ``armswing hop`` per status (outputs written in all)."""

LABELS = {
    OK: "ok",
    FELL: "fell",
    NO_TAKEOFF: "no take-off",
    NOT_AT_REST: "not at rest",
    OFF_TARGET: "off target",
}
"""Each status in words (the compare report's row labels)."""


def landing_error_m(displacement_xy_m: tuple[float, float], target_distance_m: float) -> float:
    """Horizontal distance [m] of the CoM at rest from its target:
    ``sqrt((dx - d)^2 + dy^2)``, ``(dx, dy)`` the CoM displacement from the initial rest."""
    dx, dy = displacement_xy_m
    return math.hypot(dx - target_distance_m, dy)


def run_status(
    fell: bool, took_off: bool, at_rest: bool, landing_error_m: float, tolerance_m: float
) -> str:
    """The status of a finished run (the precedence of the module docstring)."""
    if fell:
        return FELL
    if not took_off:
        return NO_TAKEOFF
    if not at_rest:
        return NOT_AT_REST
    if not landing_error_m <= tolerance_m:  # nan (no rest position) is off target too
        return OFF_TARGET
    return OK


def status_of(result: Mapping[str, Any]) -> str:
    """The status of a run.json ``result``; for a run written before the status existed,
    derived from ``fell``, ``took_off`` and ``end`` (its target was not judged)."""
    status = result.get("status")
    if isinstance(status, str):
        return status
    return run_status(
        bool(result.get("fell", False)),
        bool(result.get("took_off", True)),
        result.get("end", "rest") == "rest",
        0.0,
        math.inf,
    )


def status_message(result: Mapping[str, Any]) -> str | None:
    """One line naming a failed run's status and why; None for ``ok``."""
    status = status_of(result)
    if status == FELL:
        fall = result.get("fall") or {}
        where = (
            f" at t = {fall['time_s']:.3f} s ({fall['phase']} phase)" if "time_s" in fall else ""
        )
        return f"fell: the robot fell{where}: {fall.get('reason', 'beyond the fall thresholds')}"
    if status == NO_TAKEOFF:
        return (
            "no_takeoff: the robot did not take off: its feet were still on the ground after "
            "the planned take-off"
        )
    if status == NOT_AT_REST:
        return (
            f"not_at_rest: the run ended at t = {result.get('simulated_s', math.nan):.3f} s "
            "before the CoM velocity and the centroidal angular momentum (every axis) stayed "
            "below their rest thresholds"
        )
    if status == OFF_TARGET:
        return (
            f"off_target: the CoM came to rest {result.get('landing_error_m', math.nan):.4f} m "
            f"from its target, more than the tolerance of "
            f"{result.get('landing_tolerance_m', math.nan):g} m"
        )
    return None


__all__ = [
    "EXIT_CODES",
    "FELL",
    "LABELS",
    "NOT_AT_REST",
    "NO_TAKEOFF",
    "OFF_TARGET",
    "OK",
    "RUN_STATUSES",
    "landing_error_m",
    "run_status",
    "status_message",
    "status_of",
]
