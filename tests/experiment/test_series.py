"""Jump series: replanned from the measured landing, a fallback to rest, config and log.

What is checked here is the series' mechanics on Purple in MuJoCo: each next jump is
planned at the take-off from the predicted touch-down and flows from the touch-down into
its stance without stopping; a replan that fails (or is over its budget in realtime mode)
lands the robot to rest on the current plan with the event logged; deterministic mode
gives bit-identical runs; the log's ``jump_index`` and run.json's per-jump record agree
with the phases. (How closely each jump reaches its target is reported by ``armswing
hop``; docs/paper-notes.md, "Jump series".)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from armswing.errors import ConfigError
from armswing.experiment import series as series_module
from armswing.experiment.config import JumpConfig, load_jump_config
from armswing.experiment.series import (
    SERIES_MIN_SPEED_M_S,
    ReplanError,
    SeriesRun,
    flight_windows,
    jump_index_of_rows,
    series_jumps,
)
from armswing.wbc.profiles import phase_settings

pytestmark = pytest.mark.xdist_group("series")

SHORT = {"stand_s": 0.05, "crouch_s": 0.4, "settle_s": 0.05, "timeout_after_touchdown_s": 1.5}


def _config(scenario: str = "AS", count: int = 2, **kw) -> JumpConfig:
    return JumpConfig(
        scenario=scenario, height_m=0.10, distance_m=0.10, jump_count=count, **SHORT, **kw
    )


@pytest.fixture(scope="module")
def two_jumps_as():
    run = SeriesRun(_config("AS", 2))
    return run, run.run()


def test_the_second_jump_flows_from_the_touchdown_without_rest(two_jumps_as) -> None:
    run, outcome = two_jumps_as
    log, meta = outcome.log, outcome.metadata
    phase = list(log.column("phase"))
    order = [p for k, p in enumerate(phase) if k == 0 or p != phase[k - 1]]
    assert order == ["stand", "crouch", "jumping", "flight", "jumping", "flight", "landing"]
    series = meta["series"]
    assert series["jumps_done"] == 2 and not series["fallback"]
    assert meta["result"]["end"] == "rest" and not meta["result"]["fell"]
    assert series["min_speed_between_jumps_m_s"] > SERIES_MIN_SPEED_M_S
    # The replan of jump 2 happened at the first take-off, from a predicted touch-down.
    (replan,) = [e for e in meta["events"] if e["kind"] == "replan"]
    assert replan["jump"] == 2 and replan["status"] == "ok"
    assert replan["time_s"] == pytest.approx(series["jumps"][0]["takeoff_s"])
    assert replan["budget_s"] == pytest.approx(
        series["jumps"][0]["touchdown_s"] - series["jumps"][0]["takeoff_s"], abs=0.02
    )
    # jump_index: 1 until the rebound stance begins at the first touch-down, then 2.
    t, index = log.column("time_s"), log.column("jump_index")
    touchdown = series["jumps"][0]["touchdown_s"]
    assert set(index[t < touchdown - 1e-9]) == {1} and set(index[t >= touchdown - 1e-9]) == {2}
    assert run.stance_starts_s == [pytest.approx(touchdown)]


@pytest.mark.parametrize("scenario", ["AS", "NAS"])
def test_three_jumps_reach_their_targets_without_rest_between(scenario: str) -> None:
    """Issue criterion: 3 jumps of 0.10 m / 0.10 m, each within 0.02 m of its height and
    distance, the CoM never near rest between the first take-off and the last touch-down,
    at rest after the last."""
    outcome = SeriesRun(_config(scenario, 3)).run()
    series, result = outcome.metadata["series"], outcome.metadata["result"]
    assert series["jumps_done"] == 3 and not series["fallback"]
    for jump in series["jumps"]:
        assert abs(jump["height_m"] - 0.10) <= 0.02, jump
        assert abs(jump["distance_m"] - 0.10) <= 0.02, jump
    assert series["min_speed_between_jumps_m_s"] > SERIES_MIN_SPEED_M_S
    assert result["end"] == "rest" and not result["fell"]


def test_a_failed_replan_lands_to_rest_on_the_current_plan(monkeypatch) -> None:
    def fail(self, touchdown_state, target):
        raise ReplanError("made to fail by the test")

    monkeypatch.setattr(SeriesRun, "replan", fail)
    outcome = SeriesRun(_config("NAS", 3)).run()
    meta = outcome.metadata
    kinds = [e["kind"] for e in meta["events"]]
    assert "fallback_landing" in kinds
    replan = next(e for e in meta["events"] if e["kind"] == "replan")
    assert replan["status"] == "failed" and "made to fail" in replan["message"]
    assert meta["series"]["jumps_done"] == 1 and meta["series"]["fallback"]
    phase = list(outcome.log.column("phase"))
    assert phase.count("jumping") > 0 and "landing" in phase
    assert phase[-1] == "landing" and meta["result"]["end"] == "rest"


def test_realtime_mode_drops_a_replan_over_its_budget(monkeypatch) -> None:
    clock = iter(np.arange(0.0, 1e6, 10.0))  # every reading 10 s after the last
    monkeypatch.setattr(series_module.time, "perf_counter", lambda: float(next(clock)))
    outcome = SeriesRun(_config("NAS", 2, replan_mode="realtime")).run()
    replan = next(e for e in outcome.metadata["events"] if e["kind"] == "replan")
    assert replan["status"] == "over_budget" and not replan["within_budget"]
    assert outcome.metadata["series"]["fallback"]


def test_deterministic_series_are_bit_identical(two_jumps_as) -> None:
    _, first = two_jumps_as
    again = SeriesRun(_config("AS", 2)).run()
    a, b = first.log.to_table(), again.log.to_table()
    assert a.column_names == b.column_names and a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a[name].to_numpy(zero_copy_only=False), b[name].to_numpy(zero_copy_only=False)
        same = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else (x == y).all()
        assert same, name


def test_per_jump_results_from_a_synthetic_log() -> None:
    t = np.arange(0.0, 1.0, 0.01)
    phase = np.array(
        ["jumping"] * 20 + ["flight"] * 20 + ["jumping"] * 20 + ["flight"] * 20 + ["landing"] * 20
    )
    z = np.full(t.size, 0.7)
    z[20:40] = 0.7 + 0.1 * np.sin(np.linspace(0, np.pi, 20))
    z[60:80] = 0.7 + 0.05 * np.sin(np.linspace(0, np.pi, 20))
    feet = np.where(t < 0.4, 0.0, np.where(t < 0.8, 0.1, 0.18))
    jumps = series_jumps(t, phase, z, feet, 0.7, [0.4], 0.0)
    assert [j["jump"] for j in jumps] == [1, 2]
    assert jumps[0]["height_m"] == pytest.approx(0.1 * np.sin(np.pi * 10 / 19), abs=1e-12)
    assert jumps[0]["distance_m"] == pytest.approx(0.1) and jumps[1]["distance_m"] == pytest.approx(
        0.08
    )
    assert jumps[0]["stance_duration_s"] == pytest.approx(0.2)
    assert jumps[1]["flight_duration_s"] == pytest.approx(0.2)
    h, d = jumps[1]["height_m"], jumps[1]["distance_m"]
    assert jumps[1]["hdma_m_per_s"] == pytest.approx(np.hypot(h, d) / 0.4)
    assert flight_windows(phase) == [(20, 40), (60, 80)]
    np.testing.assert_array_equal(
        jump_index_of_rows(np.array([0.0, 0.39, 0.4, 0.9]), [0.4]), [1, 1, 2, 2]
    )


def test_series_tables_are_read_and_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "hop.toml"
    path.write_text(
        '[series]\nreplan = "realtime"\n'
        "[[series.jump]]\nheight_m = 0.10\ndistance_m = 0.10\n"
        "[[series.jump]]\nheight_m = 0.12\ndistance_m = 0.05\n"
    )
    config = load_jump_config(path)
    assert config.targets() == ((0.10, 0.10), (0.12, 0.05)) and config.is_series
    assert config.replan_mode == "realtime"
    assert JumpConfig.from_dict(config.to_dict()) == config
    assert JumpConfig(jump_count=3).targets() == ((0.15, 0.1),) * 3
    cases = {
        "[series]\ncount = 0\n": r"'jump_count' must be an integer >= 1",
        "[series]\nrepeat = 2\n": r"unknown key 'series.repeat'",
        '[series]\nreplan = "fast"\n': r"'replan_mode' must be one of",
        "[[series.jump]]\ndistance_m = 0.1\n": r"series jump 1 must have height_m",
        "[[series.jump]]\nheight_m = -0.1\n": r"series jump 1: height_m must be > 0",
        "[series]\ncount = 3\n[[series.jump]]\nheight_m = 0.1\n": r"jump_count = 3 but 1 series",
    }
    for text, message in cases.items():
        path.write_text(text)
        with pytest.raises(ConfigError, match=message):
            load_jump_config(path)


def test_the_rebound_controller_per_profile() -> None:
    from armswing.experiment.series import rebound_wbc

    ours = rebound_wbc(JumpConfig(scenario="AS"))
    assert ours.tasks == ("com", "pitch_momentum", "posture")
    assert ours.track_planned_flywheel
    landing = JumpConfig().phase_wbc("landing").config
    assert ours.config.posture == landing.posture
    table = phase_settings()["rebound"]
    for scenario in ("AS", "NAS"):  # the rebound table's CoM weight and momentum rate
        cfg = rebound_wbc(JumpConfig(scenario=scenario)).config
        assert (
            cfg.com.weight
            == table["com"]["weight"]
            == 30 * JumpConfig().phase_wbc("jumping").config.com.weight
        )
        assert cfg.pitch_momentum.kd == table["pitch_momentum"]["kd"]
    assert not rebound_wbc(JumpConfig(scenario="NAS")).track_planned_flywheel
    paper = rebound_wbc(JumpConfig(scenario="AS", controller="paper"))
    assert paper == JumpConfig(controller="paper").phase_wbc("jumping")  # as written
