"""A failure is never a success: each way a run ends has its status, exit code and row.

Purple's nominal jump (h = 0.15 m, d = 0.1 m) lands about 6 mm (AS) from its target and
comes to rest 0.64 s after touch-down; a time-out shorter than that landing ends
``not_at_rest``, a tolerance tighter than that error ends ``off_target``, and each makes
``armswing jump`` exit non-zero. A sideways push at the apex leaves the sagittal signals
(vx, vz, pitch) at rest while the robot still drifts sideways: the rest waits for vy too.
The events come from the contacts when the feet do not touch together, and a series'
replan starts from the measured state (the physics-free mock backend scripts both).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from armswing import cli
from armswing.errors import ConfigError
from armswing.experiment.config import JumpConfig
from armswing.experiment.perturbations import Perturbations
from armswing.experiment.run import JumpOutcome, JumpRun
from armswing.experiment.series import ReplanError, SeriesRun, predicted_touchdown
from armswing.experiment.status import (
    EXIT_CODES,
    RUN_STATUSES,
    run_status,
    status_message,
    status_of,
)
from armswing.robot.robot import Robot
from armswing.sim.mock_backend import MockBackend
from armswing.sweep import cell as sweep_cell
from armswing.sweep.spec import Cell
from scripted_flight import scripted_flight

SHORT = "[jump]\nstand_s = 0.1\ncrouch_s = 0.5\nsettle_s = 0.2\n"
"""A Purple AS jump with a shorter run-up (the default target)."""


def call_jump(tmp_path: Path, toml: str) -> tuple[int, str, dict[str, Any]]:
    """``armswing jump --config`` of ``toml``: exit code, stderr, run.json's result."""
    config, out = tmp_path / "jump.toml", tmp_path / "run"
    config.write_text(toml)
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        code = cli.main(["jump", "--config", str(config), "--out", str(out), "--quiet"])
    result = json.loads((out / "run.json").read_text())["result"]
    return code, err.getvalue(), result


# ------------------------------------------------------------ status and exit codes
def test_a_landing_cut_short_by_its_time_out_is_not_at_rest_and_exits_4(tmp_path: Path) -> None:
    code, stderr, result = call_jump(tmp_path, SHORT + "timeout_after_touchdown_s = 0.1\n")
    assert result["took_off"] and not result["fell"] and result["end"] == "timeout"
    assert result["status"] == "not_at_rest" and result["time_to_rest_s"] is None
    touchdown = result["phase_switch_times_s"]["landing"]
    assert result["simulated_s"] == pytest.approx(touchdown + 0.1, abs=2e-3)
    assert code == EXIT_CODES["not_at_rest"] == 4
    lines = [x for x in stderr.splitlines() if x.startswith("armswing jump:")]
    assert len(lines) == 1 and lines[0].startswith("armswing jump: not_at_rest: "), stderr


def test_a_rest_farther_than_the_tolerance_is_off_target_and_exits_5(tmp_path: Path) -> None:
    code, stderr, result = call_jump(tmp_path, SHORT + "landing_tolerance_m = 0.001\n")
    assert result["end"] == "rest" and result["time_to_rest_s"] is not None
    rest = result["distance_m"] - result["target_distance_m"]
    assert result["target_distance_m"] == 0.1
    # The error is the horizontal distance from the target (the jump stays in its plane).
    assert result["landing_error_m"] == pytest.approx(abs(rest), abs=1e-6)
    assert 0.001 < result["landing_error_m"] < 0.02  # off the tight tolerance, not the default
    assert result["status"] == "off_target" and result["landing_tolerance_m"] == 0.001
    assert code == EXIT_CODES["off_target"] == 5
    lines = [x for x in stderr.splitlines() if x.startswith("armswing jump:")]
    assert len(lines) == 1 and lines[0].startswith("armswing jump: off_target: "), stderr
    assert f"{result['landing_error_m']:.4f} m" in lines[0] and "0.001 m" in lines[0]


@pytest.mark.parametrize("bad", [-0.01, 0.0, math.nan])
def test_a_tolerance_that_is_not_positive_is_refused_in_one_line(bad: float) -> None:
    with pytest.raises(ConfigError, match=r"^jump config field 'landing_tolerance_m' must be"):
        JumpConfig(landing_tolerance_m=bad)


def test_the_status_precedence() -> None:
    """fell > no_takeoff > not_at_rest > off_target > ok, and nan is off target."""
    assert run_status(True, False, False, 1.0, 0.02) == "fell"
    assert run_status(False, False, False, 1.0, 0.02) == "no_takeoff"
    assert run_status(False, True, False, 1.0, 0.02) == "not_at_rest"
    assert run_status(False, True, True, 0.021, 0.02) == "off_target"
    assert run_status(False, True, True, math.nan, 0.02) == "off_target"
    assert run_status(False, True, True, 0.02, 0.02) == "ok"
    # A run.json written before the status: derived from fell, took_off and end.
    assert status_of({"fell": False, "took_off": True, "end": "timeout"}) == "not_at_rest"
    assert status_of({"fell": False, "took_off": False, "end": "rest"}) == "no_takeoff"
    assert status_of({"fell": False, "took_off": True, "end": "rest"}) == "ok"


# --------------------------------------------------------------- a sweep row's status
RESULTS: dict[str, dict[str, Any]] = {
    "ok": {"status": "ok", "fell": False, "took_off": True, "end": "rest"},
    "fell": {
        "status": "fell",
        "fell": True,
        "fall": {"time_s": 2.1, "phase": "landing", "reason": "torso tilt 1.20 rad > 1.0 rad"},
        "took_off": True,
        "end": "fell",
    },
    "no_takeoff": {"status": "no_takeoff", "fell": False, "took_off": False, "end": "rest"},
    "not_at_rest": {"status": "not_at_rest", "fell": False, "took_off": True, "end": "timeout"},
    "off_target": {
        "status": "off_target",
        "fell": False,
        "took_off": True,
        "end": "rest",
        "landing_error_m": 0.031,
        "landing_tolerance_m": 0.02,
    },
}
WHY = {
    "ok": "",
    "fell": "torso tilt 1.20 rad",
    "no_takeoff": "did not take off",
    "not_at_rest": "rest thresholds",
    "off_target": "0.0310 m from its target",
}


class _FakeRun:
    def __init__(self, result: dict[str, Any] | None) -> None:
        self.result = result

    def run(self) -> Any:
        if self.result is None:
            raise RuntimeError("the simulation diverged")
        return type("Outcome", (), {"metadata": {"result": {**self.result, "simulated_s": 3.0}}})


@pytest.mark.parametrize("status", [*RESULTS, "error"])
def test_a_sweep_row_has_the_status_of_its_run(
    status: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from armswing.evaluation import summary
    from armswing.experiment import run_log, runner

    columns = sweep_cell.metric_columns()  # cached from the real evaluation, before the fakes
    assert "distance_m" in columns
    result = RESULTS.get(status)
    monkeypatch.setattr(runner, "make_run", lambda config: _FakeRun(result))
    monkeypatch.setattr(runner, "save_outcome", lambda outcome, out_dir: out_dir)
    monkeypatch.setattr(run_log, "load_run", lambda path: None)
    monkeypatch.setattr(
        summary, "evaluate_run", lambda r: summary.ScenarioMetrics("AS", {"distance_m": 0.1})
    )
    cell = Cell(index=0, factors={"height_m": 0.15}, scenario="AS", seed=None, config=JumpConfig())
    row = sweep_cell.run_cell(cell)
    assert set(sweep_cell.STATUSES) == {*RUN_STATUSES, "error"}
    assert row["status"] == status and row["status"] in sweep_cell.STATUSES
    if status == "error":
        assert row["message"].startswith("RuntimeError: the simulation diverged")
        assert row["distance_m"] is None
    else:
        assert WHY[status] in row["message"] and (row["message"] == "") == (status == "ok")
        assert row["distance_m"] == 0.1 and row["simulated_s"] == 3.0
        assert (status_message({**RESULTS[status], "simulated_s": 3.0}) or "") == row["message"]


# ------------------------------------------------------------ rest on every axis
PUSH_OFFSET_S = 0.9
"""The push is set at the apex and lands this long after it: 0.74 s after the touch-down,
in the dwell of the sagittal rest (vx, vz and pitch at rest from 0.62 s after the
touch-down), so that only vy (and the roll momentum) tell it."""
PUSHED = JumpConfig(
    scenario="NAS",
    stand_s=0.1,
    crouch_s=0.5,
    settle_s=0.2,
    perturbation=Perturbations.from_table(
        {
            "push": {
                "at": "apex",
                "offset_s": PUSH_OFFSET_S,
                "impulse_n_s": 2.5,
                "direction": [0.0, 1.0, 0.0],
            }
        }
    ),
)
STILL = (
    ("com_vx_m_per_s", "rest_speed_m_per_s"),
    ("com_vy_m_per_s", "rest_speed_m_per_s"),
    ("com_vz_m_per_s", "rest_speed_m_per_s"),
    ("hg_roll_n_m_s", "rest_momentum_n_m_s"),
    ("hg_pitch_n_m_s", "rest_momentum_n_m_s"),
    ("hg_yaw_n_m_s", "rest_momentum_n_m_s"),
)
"""Each signal of the rest and the config field of its threshold."""


@pytest.fixture(scope="module")
def nominal_and_pushed() -> tuple[JumpOutcome, JumpOutcome]:
    nominal = JumpRun(PUSHED.with_overrides(perturbation=Perturbations())).run()
    return nominal, JumpRun(PUSHED).run()


def test_a_push_direction_must_be_three_nonzero_numbers() -> None:
    for bad, match in (([0, 1], "must be 3 numbers"), ([0, 0, 0], "must not be zero")):
        with pytest.raises(ConfigError, match=rf"^<config>: perturbation.push.direction {match}"):
            Perturbations.from_table({"push": {"at": "apex", "direction": bad}})


def test_the_rest_waits_for_a_sideways_push_to_die_out(
    nominal_and_pushed: tuple[JumpOutcome, JumpOutcome],
) -> None:
    nominal, pushed = nominal_and_pushed
    cfg = PUSHED
    push = next(e for e in pushed.metadata["events"] if e["kind"] == "push")
    assert push["force_in_world_n"][0] == 0.0 and push["force_in_world_n"][1] > 0.0
    r0, r1 = nominal.metadata["result"], pushed.metadata["result"]
    assert r0["end"] == r1["end"] == "rest" and not r1["fell"]
    log = pushed.log
    t, vy = log.column("time_s"), log.column("com_vy_m_per_s")
    rest = r1["phase_switch_times_s"]["rest"]
    touchdown = r1["phase_switch_times_s"]["landing"]
    speed = cfg.rest_speed_m_per_s
    after_push = (t >= push["time_s"]) & (t < push["time_s"] + 0.1)
    assert np.abs(vy[after_push]).max() > 3 * speed  # the push moved the robot sideways
    # The sagittal signals did not see it: still through the push, vy not.
    sagittal_still = np.ones(len(t), dtype=bool)
    for column, field in (STILL[0], STILL[2], STILL[4]):
        sagittal_still &= np.abs(log.column(column)) < getattr(cfg, field)
    assert sagittal_still[after_push].all()
    # The rest waits for the lateral motion to die out: it begins after the push, later
    # than the nominal jump's from the touch-down; and for the dwell from it every axis is
    # still, vy too.
    assert rest > push["time_s"]
    assert r1["time_to_rest_s"] > r0["time_to_rest_s"] + 0.1, (r0, r1)
    assert rest - touchdown == pytest.approx(r1["time_to_rest_s"])
    dwell = (t >= rest) & (t < rest + cfg.rest_dwell_s)
    for column, field in STILL:
        assert np.abs(log.column(column)[dwell]).max() < getattr(cfg, field), column
    before = int(np.searchsorted(t, rest)) - 1
    assert abs(vy[before]) >= speed or abs(log.column("hg_roll_n_m_s")[before]) >= (
        cfg.rest_momentum_n_m_s
    )


# ------------------------------------------------------- events from the contacts
MOCK = JumpConfig(stand_s=0.02, crouch_s=0.05, settle_s=0.02, rest_dwell_s=0.02)
STAGGER_S = 0.020


def test_take_off_when_no_foot_touches_and_touch_down_at_the_first_contact(
    purple: Robot,
) -> None:
    """The right foot lifts first and lands last, the left 20 ms after it and before it:
    the take-off is the left's lift (no foot in contact), the touch-down the left's
    contact (the first foot's), to the tick."""
    t_jump = MOCK.stand_s + MOCK.crouch_s + MOCK.settle_s
    probe = JumpRun(MOCK, backend=MockBackend(purple))
    right_lifts = t_jump + probe.plan.takeoff_s - STAGGER_S
    left_lifts = right_lifts + STAGGER_S
    left_lands = left_lifts + 0.2
    right_lands = left_lands + STAGGER_S

    def contacts(time_s: float) -> tuple[bool, bool]:
        left_up = left_lifts - 1e-9 <= time_s < left_lands - 1e-9
        right_up = right_lifts - 1e-9 <= time_s < right_lands - 1e-9
        return (not left_up, not right_up)

    outcome = JumpRun(MOCK, plan=probe.plan, backend=MockBackend(purple, foot_contacts=contacts))
    result = outcome.run().metadata["result"]
    switches = result["phase_switch_times_s"]
    assert switches["flight"] == pytest.approx(left_lifts, abs=1e-9)
    assert switches["landing"] == pytest.approx(left_lands, abs=1e-9)
    assert result["took_off"] and result["end"] == "rest"


# ------------------------------------------------- a series replans from the measure
FLIGHT_VELOCITY_M_S = np.array([0.37, 0.0, 0.61])
"""The base's (and CoM's: the mock's joints do not move) velocity in the mock's flight."""


class _FlyingMock(MockBackend):
    """The mock whose base moves at :data:`FLIGHT_VELOCITY_M_S` while no foot touches."""

    def step(self, torques_nm: np.ndarray) -> Any:
        feet = self.foot_contacts(self.time_s) if callable(self.foot_contacts) else (True, True)
        self._v[:] = 0.0
        if not any(feet):
            self._v[:3] = FLIGHT_VELOCITY_M_S
        return super().step(torques_nm)


def test_a_series_replans_from_the_measured_take_off_not_the_plan(
    purple: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    config = MOCK.with_overrides(scenario="NAS", jump_count=2)
    seen: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def capture(self: SeriesRun, touchdown_state: np.ndarray, target: Any) -> Any:
        state = self.control_state
        seen.append(
            (
                touchdown_state.copy(),
                state.com_position_in_world_m.copy(),
                state.com_velocity_in_world_m_s.copy(),
            )
        )
        raise ReplanError("captured by the test")

    monkeypatch.setattr(SeriesRun, "replan", capture)
    _, _, _, contacts = scripted_flight(config, purple, SeriesRun)
    run = SeriesRun(config, backend=_FlyingMock(purple, foot_contacts=contacts))
    run.run()
    assert len(seen) == 1
    state, com_m, com_v = seen[0]
    np.testing.assert_allclose(com_v, FLIGHT_VELOCITY_M_S, atol=1e-9)  # the measure
    plan = run.plans[0]
    planned_vx = plan.takeoff_velocity_in_world_m_s[0]
    assert abs(planned_vx - FLIGHT_VELOCITY_M_S[0]) > 0.2  # the plan would differ
    # The touch-down predicted from the measured take-off: its horizontal speed, and the
    # vertical speed of a ballistic fall from the measured height and vertical speed.
    assert state[2] == pytest.approx(FLIGHT_VELOCITY_M_S[0], abs=1e-9)
    g = plan.gravity_m_s2
    z_td = float(state[1])
    drop = max(com_m[2] - config.ground_height_m - z_td, 0.0)
    assert state[3] == pytest.approx(-math.sqrt(FLIGHT_VELOCITY_M_S[2] ** 2 + 2 * g * drop))
    expected, _ = predicted_touchdown(plan, com_m, com_v, config.ground_height_m, (0.0, 0.0), g)
    np.testing.assert_allclose(state, expected, atol=1e-12)
