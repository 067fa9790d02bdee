"""The phases of one jump and how each one ends (paper sec. V), as data.

One record per phase (:data:`PHASES`) is all the phase is: the controller it runs, the
function that builds its references and the one that says which feet its QP holds
(:mod:`armswing.experiment.phase_references`), the label its rows get in the log's
``phase`` column, and its exits: the event that ends it, the check that decides the event
from the simulation and the action that follows it (:mod:`armswing.experiment.phase_events`),
and the phase that follows. :class:`~armswing.experiment.run.JumpRun` runs the table; a
new phase is a new record::

    stand --(stand_s)--> crouch --(crouch_s)--> settle --(settle_s)--> jumping
    jumping --(take-off: no foot in contact for takeoff_debounce_s, CoM vz >= 0)--> flight
    jumping --(no_takeoff: in contact takeoff_guard_s after the planned take-off)--> landing
    flight --(touch-down: a contact, touchdown_min_flight_s after take-off)--> landing
           (a jump series' ``on_touchdown`` rebounds into its next ``jumping`` instead)
    landing --(at rest for rest_dwell_s)--> rest --(record_after_rest_s more)--> end
    landing --(timeout_after_touchdown_s after the touch-down, not at rest)--> end
    any phase --(fall)--> fell;  any phase --(the run's time limit)--> end

``settle`` and ``rest`` are phases of the machine but not of the log: ``settle`` is logged
as ``crouch`` and ``rest`` as ``landing`` (their controller and references are those
phases'), so the log's ``phase`` column and ``run.json``'s ``phase_switch_times_s`` keep
their names.

When the exits are checked (:class:`Check`): the phase's own ``BEFORE_CONTROL`` exits at
the start of a tick, from the observation (at most one fires: a switch takes effect in
that tick's control, and the next phase's exits wait for the next tick, unless nothing the
controller or the log sees changes, :meth:`PhaseSpec.unseen_switch_to`: crouch to settle);
after the tick is logged, from the same state, a fall first (:data:`FALL`), then the
phase's own ``AFTER_LOG`` exits (at most one fires), then the run's time limit
(:data:`TIME_LIMIT`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from enum import StrEnum

from armswing.errors import SimulationError
from armswing.experiment import phase_events as events
from armswing.experiment import phase_references as refs
from armswing.experiment.phase_context import PhaseContext, TickReferences
from armswing.experiment.phase_events import EventAction, EventCheck

ReferenceFn = Callable[[PhaseContext, float], TickReferences]
"""A phase's references at a time [s]: ``(ctx, t_s) -> TickReferences``."""
ContactsFn = Callable[[PhaseContext, float, tuple[bool, bool]], tuple[bool, bool]]
"""The feet a phase's QP holds, from the measured contacts: ``(ctx, t_s, measured)``."""
ReleaseFn = Callable[[PhaseContext, float], bool]
"""Whether a phase's QP may release the feet when none keeps them planted."""


class Phase(StrEnum):
    """A phase of the jump's machine (its value is the name the log and run.json use)."""

    STAND = "stand"
    CROUCH = "crouch"
    SETTLE = "settle"
    JUMPING = "jumping"
    """The push-off (of a series: also each rebound stance)."""
    FLIGHT = "flight"
    LANDING = "landing"
    REST = "rest"
    """At rest after the landing: recorded ``record_after_rest_s`` more, then the end."""
    FELL = "fell"
    """End state: the robot fell (the run stops at once)."""
    END = "end"
    """End state: the run is over (recorded after rest, or out of time)."""


class Event(StrEnum):
    """What ends a phase (each decided by its exit's check, :mod:`armswing.experiment.phase_events`)."""

    STAND_DONE = "stand_done"
    """``stand_s`` elapsed."""
    CROUCH_DONE = "crouch_done"
    """``stand_s + crouch_s`` elapsed."""
    SETTLE_DONE = "settle_done"
    """``stand_s + crouch_s + settle_s`` elapsed: the push-off begins."""
    TAKEOFF = "takeoff"
    """No foot in contact for ``takeoff_debounce_s``, in the second half of the planned
    push-off, the CoM not sinking; the event's time is the first tick of that stretch."""
    NO_TAKEOFF = "no_takeoff"
    """Still in contact ``takeoff_guard_s`` after the planned take-off."""
    TOUCHDOWN = "touchdown"
    """A foot in contact, ``touchdown_min_flight_s`` or more after the take-off."""
    AT_REST = "at_rest"
    """Every component of the CoM velocity (x, y, z) and of the centroidal angular momentum
    (roll, pitch, yaw) below its rest threshold for ``rest_dwell_s``; the event's time is
    the start of that stretch."""
    RECORDED_AFTER_REST = "recorded_after_rest"
    """``rest_dwell_s + record_after_rest_s`` after the start of the rest."""
    LANDING_TIMEOUT = "landing_timeout"
    """``timeout_after_touchdown_s`` after the touch-down, not at rest."""
    FALL = "fall"
    """Torso tilted or CoM sunk beyond the fall thresholds."""
    TIME_LIMIT = "time_limit"
    """The run's simulated time (or its log's capacity) is spent."""


class Check(StrEnum):
    """When in a tick an exit is checked."""

    BEFORE_CONTROL = "before_control"
    """From the tick's observation, before its references and control."""
    AFTER_LOG = "after_log"
    """From the same state, after the tick's row is logged (the end conditions)."""


END_STATES = frozenset({Phase.FELL, Phase.END})
"""The phases that end the run: the loop stops as soon as it enters one."""


@dataclass(frozen=True)
class Exit:
    """One way out of a phase.

    Attributes:
        event: What ends the phase.
        next_phase: The phase that follows.
        detect: The check that decides the event (its time, or None).
        check: When in the tick the event is checked.
        action: What the event brings (may choose the next phase); None: nothing.
        hook_may_choose: Other phases a run's hook may choose instead of ``next_phase``
            (a series' ``on_touchdown`` rebounds into ``jumping``).
    """

    event: Event
    next_phase: Phase
    detect: EventCheck
    check: Check = Check.BEFORE_CONTROL
    action: EventAction | None = None
    hook_may_choose: tuple[Phase, ...] = ()

    @property
    def next_phases(self) -> tuple[Phase, ...]:
        """Every phase this exit may lead to."""
        return (self.next_phase, *self.hook_may_choose)

    def chosen(self, phase: str) -> Phase:
        """``phase`` (a hook's choice) as one of :attr:`next_phases`."""
        if phase not in self.next_phases:
            raise SimulationError(
                f"after the {self.event.value} event the run may go to "
                f"{[p.value for p in self.next_phases]}, not {phase!r}"
            )
        return Phase(phase)


FALL = Exit(Event.FALL, Phase.FELL, events.fell, Check.AFTER_LOG)
"""Checked in every phase, first of the end conditions."""
TIME_LIMIT = Exit(Event.TIME_LIMIT, Phase.END, events.out_of_time, Check.AFTER_LOG)
"""Checked in every phase, last of the end conditions."""


@dataclass(frozen=True)
class PhaseSpec:
    """What a phase does and how it ends.

    Attributes:
        phase: The phase.
        controller: The controller it runs (one of
            :data:`~armswing.wbc.profiles.CONTROLLER_PHASES`).
        references: Builds its references each tick.
        contacts: The feet its QP holds each tick.
        log_label: Its rows' value in the log's ``phase`` column.
        exits: Its own exits, in the order they are checked.
        may_release: Whether its QP may release the feet (the take-off).
        records_switch: Whether its first entry's time goes to run.json's
            ``phase_switch_times_s`` (under its name).
    """

    phase: Phase
    controller: Phase
    references: ReferenceFn
    contacts: ContactsFn
    log_label: Phase
    exits: tuple[Exit, ...]
    may_release: ReleaseFn = refs.never_release
    records_switch: bool = True

    def __post_init__(self) -> None:
        # Each check's exits, gathered once: the loop asks for them twice a tick.
        by_check = {check: tuple(e for e in self.exits if e.check is check) for check in Check}
        object.__setattr__(self, "_exits_by_check", by_check)

    def exits_checked(self, check: Check) -> tuple[Exit, ...]:
        """Its own exits checked at ``check``, in order."""
        exits: tuple[Exit, ...] = self._exits_by_check[check]  # type: ignore[attr-defined]
        return exits

    def unseen_switch_to(self, other: PhaseSpec) -> bool:
        """Whether a switch to ``other`` changes nothing the controller or the log sees (then,
        before the control, ``other``'s exits are checked in the same tick: such a switch
        takes no tick)."""
        return (self.controller, self.references, self.contacts, self.log_label) == (
            other.controller,
            other.references,
            other.contacts,
            other.log_label,
        )


def _phase_table(specs: Iterable[PhaseSpec]) -> Mapping[Phase, PhaseSpec]:
    return {spec.phase: spec for spec in specs}


PHASES: Mapping[Phase, PhaseSpec] = _phase_table(
    (
        PhaseSpec(
            Phase.STAND,
            controller=Phase.STAND,
            references=refs.stand_references,
            contacts=refs.planted_contacts,
            log_label=Phase.STAND,
            exits=(Exit(Event.STAND_DONE, Phase.CROUCH, events.stand_done),),
            records_switch=False,
        ),
        PhaseSpec(
            Phase.CROUCH,
            controller=Phase.STAND,
            references=refs.crouch_references,
            contacts=refs.planted_contacts,
            log_label=Phase.CROUCH,
            exits=(Exit(Event.CROUCH_DONE, Phase.SETTLE, events.crouch_done),),
        ),
        PhaseSpec(
            Phase.SETTLE,
            controller=Phase.STAND,
            references=refs.crouch_references,  # the crouch's end, held
            contacts=refs.planted_contacts,
            log_label=Phase.CROUCH,
            exits=(
                Exit(
                    Event.SETTLE_DONE,
                    Phase.JUMPING,
                    events.settle_done,
                    action=events.start_push_off,
                ),
            ),
            records_switch=False,
        ),
        PhaseSpec(
            Phase.JUMPING,
            controller=Phase.JUMPING,
            references=refs.push_off_references,
            contacts=refs.push_off_contacts,
            log_label=Phase.JUMPING,
            exits=(
                Exit(Event.TAKEOFF, Phase.FLIGHT, events.took_off, action=events.start_flight),
                Exit(
                    Event.NO_TAKEOFF,
                    Phase.LANDING,
                    events.no_takeoff,
                    action=events.land_without_flight,
                ),
            ),
            may_release=refs.push_off_may_release,
        ),
        PhaseSpec(
            Phase.FLIGHT,
            controller=Phase.FLIGHT,
            references=refs.flight_references,
            contacts=refs.no_contacts,
            log_label=Phase.FLIGHT,
            exits=(
                Exit(
                    Event.TOUCHDOWN,
                    Phase.LANDING,
                    events.touched_down,
                    action=events.touch_down,
                    hook_may_choose=(Phase.JUMPING,),
                ),
            ),
        ),
        PhaseSpec(
            Phase.LANDING,
            controller=Phase.LANDING,
            references=refs.landing_references,
            contacts=refs.landing_contacts,
            log_label=Phase.LANDING,
            exits=(
                Exit(Event.AT_REST, Phase.REST, events.rested, Check.AFTER_LOG),
                Exit(Event.LANDING_TIMEOUT, Phase.END, events.landing_timed_out, Check.AFTER_LOG),
            ),
        ),
        PhaseSpec(
            Phase.REST,
            controller=Phase.LANDING,
            references=refs.landing_references,
            contacts=refs.landing_contacts,
            log_label=Phase.LANDING,
            exits=(
                Exit(
                    Event.RECORDED_AFTER_REST,
                    Phase.END,
                    events.recorded_after_rest,
                    Check.AFTER_LOG,
                ),
            ),
        ),
    )
)
"""The phase machine of one jump (see the module docstring), in the order of a jump."""

FIRST_PHASE = Phase.STAND


@dataclass(frozen=True)
class PhaseSwitch:
    """One switch of a run's phase machine (``JumpRun.phase_switches``).

    Attributes:
        time_s: The event's time [s] (a take-off's and a rest's: the start of the stretch
            that confirmed it; else the tick's).
        event: What ended ``from_phase``.
        from_phase: The phase left.
        to_phase: The phase entered.
    """

    time_s: float
    event: Event
    from_phase: Phase
    to_phase: Phase


RECORDED_SWITCHES = tuple(spec.phase for spec in PHASES.values() if spec.records_switch)

LOG_PHASES: tuple[str, ...] = tuple(dict.fromkeys(str(spec.log_label) for spec in PHASES.values()))
"""The values of a log's ``phase`` column, in the order a jump meets them (the machine's
phases under their log labels: stand, crouch, jumping, flight, landing)."""
"""The phases whose first entry run.json records (``phase_switch_times_s``), in order."""


__all__ = [
    "END_STATES",
    "FALL",
    "FIRST_PHASE",
    "PHASES",
    "RECORDED_SWITCHES",
    "TIME_LIMIT",
    "Check",
    "Event",
    "Exit",
    "Phase",
    "PhaseSpec",
    "PhaseSwitch",
]
