"""The jump's phase machine: its table (armswing.experiment.phases) is complete and
consistent, and a scripted jump on the physics-free mock backend goes through it in order.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.errors import SimulationError
from armswing.experiment import phase_references as refs
from armswing.experiment.config import JumpConfig
from armswing.experiment.phases import (
    END_STATES,
    FALL,
    FIRST_PHASE,
    PHASES,
    RECORDED_SWITCHES,
    TIME_LIMIT,
    Check,
    Event,
    Phase,
)
from armswing.experiment.run import JumpRun
from armswing.robot.robot import Robot
from armswing.sim.backend import Observation
from armswing.sim.mock_backend import MockBackend
from armswing.wbc import CONTROLLER_PHASES
from scripted_flight import scripted_flight

CONFIG = JumpConfig(stand_s=0.02, crouch_s=0.05, settle_s=0.02, rest_dwell_s=0.02)
REFERENCE_BUILDERS = {
    refs.stand_references,
    refs.crouch_references,
    refs.push_off_references,
    refs.flight_references,
    refs.landing_references,
}
"""The phases' reference functions (armswing.experiment.phase_references)."""


def _successors(phase: Phase) -> set[Phase]:
    spec = PHASES[phase]
    common = (FALL, TIME_LIMIT)
    return {p for e in (*spec.exits, *common) for p in e.next_phases}


def _reachable(start: Phase) -> set[Phase]:
    seen, todo = {start}, [start]
    while todo:
        for nxt in _successors(todo.pop()) - seen:
            seen.add(nxt)
            if nxt not in END_STATES:
                todo.append(nxt)
    return seen


def test_every_phase_has_one_record_and_every_exit_names_a_known_phase() -> None:
    assert set(PHASES) | END_STATES == set(Phase)
    assert not set(PHASES) & END_STATES
    for phase, spec in PHASES.items():
        assert spec.phase is phase
        assert spec.controller in CONTROLLER_PHASES
        assert spec.references in REFERENCE_BUILDERS
        assert callable(spec.contacts) and callable(spec.may_release)
        assert spec.log_label in PHASES
        for exit_ in spec.exits:
            assert set(exit_.next_phases) <= set(Phase), (phase, exit_)
            assert exit_.next_phase is not phase
            assert callable(exit_.detect)
        events = [e.event for e in spec.exits]
        assert len(events) == len(set(events)), phase


def test_every_phase_is_reachable_from_stand_and_leads_to_an_end() -> None:
    assert FIRST_PHASE is Phase.STAND
    assert _reachable(FIRST_PHASE) == set(Phase)
    for phase in PHASES:
        assert _reachable(phase) & END_STATES, phase


def test_rest_and_fall_end_the_run() -> None:
    assert Phase.FELL in END_STATES and FALL.next_phase is Phase.FELL
    assert TIME_LIMIT.next_phase in END_STATES
    # At rest the run only records on: every exit of the rest ends it.
    rest = PHASES[Phase.REST]
    assert rest.exits and all(set(e.next_phases) <= END_STATES for e in rest.exits)
    assert [e.next_phase for e in PHASES[Phase.LANDING].exits] == [Phase.REST, Phase.END]


def test_the_table_reads_as_the_jump() -> None:
    def exits(phase: Phase) -> list[tuple[Event, Phase, Check]]:
        return [(e.event, e.next_phase, e.check) for e in PHASES[phase].exits]

    before, after = Check.BEFORE_CONTROL, Check.AFTER_LOG
    assert list(PHASES) == [
        Phase.STAND,
        Phase.CROUCH,
        Phase.SETTLE,
        Phase.JUMPING,
        Phase.FLIGHT,
        Phase.LANDING,
        Phase.REST,
    ]
    assert exits(Phase.STAND) == [(Event.STAND_DONE, Phase.CROUCH, before)]
    assert exits(Phase.CROUCH) == [(Event.CROUCH_DONE, Phase.SETTLE, before)]
    assert exits(Phase.SETTLE) == [(Event.SETTLE_DONE, Phase.JUMPING, before)]
    assert exits(Phase.JUMPING) == [
        (Event.TAKEOFF, Phase.FLIGHT, before),
        (Event.NO_TAKEOFF, Phase.LANDING, before),
    ]
    assert exits(Phase.FLIGHT) == [(Event.TOUCHDOWN, Phase.LANDING, before)]
    assert PHASES[Phase.FLIGHT].exits[0].hook_may_choose == (Phase.JUMPING,)  # a rebound
    assert exits(Phase.LANDING) == [
        (Event.AT_REST, Phase.REST, after),
        (Event.LANDING_TIMEOUT, Phase.END, after),
    ]
    assert exits(Phase.REST) == [(Event.RECORDED_AFTER_REST, Phase.END, after)]
    # stand, crouch and settle run the stand controller; settle and rest are logged as
    # the crouch and the landing, so the log and run.json keep their phase names.
    assert {p: PHASES[p].controller for p in PHASES} == {
        Phase.STAND: Phase.STAND,
        Phase.CROUCH: Phase.STAND,
        Phase.SETTLE: Phase.STAND,
        Phase.JUMPING: Phase.JUMPING,
        Phase.FLIGHT: Phase.FLIGHT,
        Phase.LANDING: Phase.LANDING,
        Phase.REST: Phase.LANDING,
    }
    assert PHASES[Phase.SETTLE].log_label is Phase.CROUCH
    assert PHASES[Phase.REST].log_label is Phase.LANDING
    assert RECORDED_SWITCHES == ("crouch", "jumping", "flight", "landing", "rest")


def test_only_the_crouch_to_settle_switch_takes_no_tick() -> None:
    unseen = [
        (phase, e.next_phase)
        for phase, spec in PHASES.items()
        for e in spec.exits_checked(Check.BEFORE_CONTROL)
        if e.next_phase in PHASES and spec.unseen_switch_to(PHASES[e.next_phase])
    ]
    assert unseen == [(Phase.CROUCH, Phase.SETTLE)]


def test_a_hook_may_choose_only_the_phases_its_exit_allows() -> None:
    touchdown = PHASES[Phase.FLIGHT].exits[0]
    assert touchdown.chosen("jumping") is Phase.JUMPING
    with pytest.raises(SimulationError, match=r"after the touchdown event the run may go to"):
        touchdown.chosen("stand")


def _scripted_run(purple: Robot, takes_off: bool) -> tuple[JumpRun, float, float]:
    """A jump on the mock backend whose feet leave the ground at the planned take-off and
    touch it 0.2 s later (or never leave it); the robot does not move, so it is at rest
    as soon as it lands."""
    plan, takeoff, touchdown, contacts = scripted_flight(CONFIG, purple, takes_off=takes_off)
    run = JumpRun(CONFIG, plan=plan, backend=MockBackend(purple, foot_contacts=contacts))
    return run, takeoff, touchdown


def test_a_scripted_jump_goes_through_the_phases_in_order(purple: Robot) -> None:
    run, takeoff, touchdown = _scripted_run(purple, takes_off=True)
    outcome = run.run()
    switches = [(s.from_phase, s.event, s.to_phase) for s in run.phase_switches]
    assert switches == [
        (Phase.STAND, Event.STAND_DONE, Phase.CROUCH),
        (Phase.CROUCH, Event.CROUCH_DONE, Phase.SETTLE),
        (Phase.SETTLE, Event.SETTLE_DONE, Phase.JUMPING),
        (Phase.JUMPING, Event.TAKEOFF, Phase.FLIGHT),
        (Phase.FLIGHT, Event.TOUCHDOWN, Phase.LANDING),
        (Phase.LANDING, Event.AT_REST, Phase.REST),
        (Phase.REST, Event.RECORDED_AFTER_REST, Phase.END),
    ]
    at = {s.to_phase: s.time_s for s in run.phase_switches}
    dt = CONFIG.control_dt_s
    assert at[Phase.CROUCH] == pytest.approx(CONFIG.stand_s, abs=0.5 * dt)
    assert at[Phase.SETTLE] == pytest.approx(CONFIG.stand_s + CONFIG.crouch_s, abs=0.5 * dt)
    assert at[Phase.JUMPING] == pytest.approx(run.t_jump_s, abs=1e-12)
    assert at[Phase.FLIGHT] == pytest.approx(takeoff, abs=1e-9)  # the debounce's start
    assert at[Phase.LANDING] == pytest.approx(touchdown, abs=1e-9)
    # The log and run.json keep their phase names: settle is logged as the crouch, rest
    # as the landing, and each recorded switch is the machine's.
    phase = list(outcome.log.column("phase"))
    order = [p for k, p in enumerate(phase) if k == 0 or p != phase[k - 1]]
    assert order == ["stand", "crouch", "jumping", "flight", "landing"]
    recorded = outcome.metadata["result"]["phase_switch_times_s"]
    assert list(recorded) == list(RECORDED_SWITCHES)
    assert recorded == {p.value: at[Phase(p)] for p in RECORDED_SWITCHES}
    assert outcome.metadata["result"]["end"] == "rest"
    # The run records on record_after_rest_s after the rest is confirmed.
    end_s = at[Phase.END]
    assert end_s - at[Phase.REST] >= CONFIG.rest_dwell_s + CONFIG.record_after_rest_s
    assert outcome.log.column("time_s")[-1] == end_s


def test_a_scripted_jump_that_never_takes_off_lands_after_the_guard(purple: Robot) -> None:
    run, takeoff, _ = _scripted_run(purple, takes_off=False)
    outcome = run.run()
    switches = [(s.from_phase, s.event, s.to_phase) for s in run.phase_switches]
    assert switches == [
        (Phase.STAND, Event.STAND_DONE, Phase.CROUCH),
        (Phase.CROUCH, Event.CROUCH_DONE, Phase.SETTLE),
        (Phase.SETTLE, Event.SETTLE_DONE, Phase.JUMPING),
        (Phase.JUMPING, Event.NO_TAKEOFF, Phase.LANDING),
        (Phase.LANDING, Event.AT_REST, Phase.REST),
        (Phase.REST, Event.RECORDED_AFTER_REST, Phase.END),
    ]
    landing_s = run.phase_switches[3].time_s
    assert landing_s > takeoff + CONFIG.takeoff_guard_s
    assert landing_s == pytest.approx(takeoff + CONFIG.takeoff_guard_s, abs=CONFIG.control_dt_s)
    result = outcome.metadata["result"]
    assert not result["took_off"] and result["phase_switch_times_s"]["flight"] is None
    assert [e["kind"] for e in outcome.metadata["events"]].count("no_takeoff") == 1


class _SinkingBackend(MockBackend):
    """The mock backend with the base moving at a constant vertical speed from the reset."""

    def __init__(self, robot: Robot, vz_m_s: float, **kwargs: object) -> None:
        super().__init__(robot, **kwargs)  # type: ignore[arg-type]
        self.vz_m_s = vz_m_s

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        moving = np.zeros(self.robot.nv)
        moving[2] = self.vz_m_s  # the base's z rate (the base is upright: world z)
        return super().reset(q, moving)


@pytest.mark.parametrize(("vz_m_s", "takes_off"), [(-0.05, False), (0.05, True)])
def test_the_soles_leaving_the_ground_while_the_com_sinks_is_no_take_off(
    purple: Robot, vz_m_s: float, takes_off: bool
) -> None:
    """A plan's countermovement may press the soles lightly; tracked with an error, the
    soles lose the ground while the CoM still moves down. That is no take-off: the push-off
    goes on until its guard. The same contact loss with the CoM rising is one."""
    plan, _, _, contacts = scripted_flight(CONFIG, purple)
    backend = _SinkingBackend(purple, vz_m_s, foot_contacts=contacts)
    run = JumpRun(CONFIG, plan=plan, backend=backend)
    run.run()
    events = [s.event for s in run.phase_switches]
    assert (Event.TAKEOFF in events) is takes_off
    assert (Event.NO_TAKEOFF in events) is not takes_off


def test_at_rest_needs_every_component_below_its_threshold() -> None:
    """``at_rest``: each of the three CoM velocity and the three angular momentum
    components strictly below its threshold in absolute value; NaN is never still."""
    import numpy as np

    from armswing.experiment.phase_events import at_rest

    still_v, still_h = np.array([0.01, -0.01, 0.0]), np.array([0.0, -0.02, 0.02])
    assert at_rest(still_v, still_h, 0.05, 0.05)
    for k in range(3):
        for bad in (0.05, -0.06, np.nan):
            v, h = still_v.copy(), still_h.copy()
            v[k] = bad
            assert not at_rest(v, still_h, 0.05, 0.05)
            h[k] = bad
            assert not at_rest(still_v, h, 0.05, 0.05)
