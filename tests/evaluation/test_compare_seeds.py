"""``armswing compare --seeds N`` end to end: real jumps of one profile, N noise seeds per
scenario on the sweep engine, their medians and intervals in metrics.json, tables.md and
report.html; a second call reuses every run; bad options are refused before anything runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from armswing.cli import main

pytestmark = pytest.mark.xdist_group("compare_seeds")

SEEDS = 2
SHORT_JUMP = """
[jump]
stand_s = 0.05
crouch_s = 0.4
settle_s = 0.05
timeout_after_touchdown_s = 1.0
record_after_rest_s = 0.0
"""
KEYS = ("hdma_m_per_s", "stabilization_time_s", "energy_total_j", "reached_height_m")


def _compare(out: Path, config: Path) -> int:
    return main(
        [
            "compare",
            "--out",
            str(out),
            "--config",
            str(config),
            "--profiles",
            "armswing",
            "--seeds",
            str(SEEDS),
            "--workers",
            "0",
            "--no-ablation",
            "--no-video",
            "--quiet",
        ]
    )


@pytest.fixture(scope="module")
def seeded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("seeds")
    config = root / "short.toml"
    config.write_text(SHORT_JUMP)
    out = root / "out"
    assert _compare(out, config) == 0
    return out, config


def test_metrics_json_holds_each_metrics_spread_over_the_seeds(seeded: tuple[Path, Path]) -> None:
    out, _ = seeded
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["seeds"]["n_seeds"] == SEEDS
    assert doc["seeds"]["noise"]["joint_position_rad"] == 1e-4
    assert doc["seeds"]["noise"]["joint_velocity_rad_s"] == 0.0
    assert "type 1" in doc["seeds"]["interval"] and "seed k" in doc["seeds"]["pairing"]
    assert list(doc["profiles"]) == ["armswing"]
    pair = doc["profiles"]["armswing"]
    spread = pair["spread"]
    assert spread["seeds"] == list(range(SEEDS))
    assert spread["failed"] == {"AS": {}, "NAS": {}}
    rows = {
        (r["scenario"], r["seed"]): r
        for r in pq.read_table(out / "seeds" / "results.parquet").to_pylist()
    }
    assert sorted(rows) == [(s, k) for s in ("AS", "NAS") for k in range(SEEDS)]
    for key in KEYS:
        for block in ("AS", "NAS", "difference", "change"):
            entry = spread[block][key]
            assert entry["n"] == SEEDS, (block, key)
            assert entry["low"] <= entry["median"] <= entry["high"], (block, key)
        for scenario in ("AS", "NAS"):  # the seeds' own values, 2 seeds: min, mean, max
            values = sorted(rows[(scenario, k)][key] for k in range(SEEDS))
            entry = spread[scenario][key]
            assert entry["low"] == pytest.approx(values[0], rel=1e-9)
            assert entry["high"] == pytest.approx(values[-1], rel=1e-9)
            assert entry["median"] == pytest.approx(sum(values) / 2, rel=1e-9)
        diffs = sorted(rows[("AS", k)][key] - rows[("NAS", k)][key] for k in range(SEEDS))
        assert spread["difference"][key]["low"] == pytest.approx(diffs[0], rel=1e-9)
        assert spread["difference"][key]["high"] == pytest.approx(diffs[-1], rel=1e-9)
    # the noise moves the jump: the seeds differ from each other (and the nominal run is
    # kept as it was, with its own keys)
    assert spread["AS"]["reached_height_m"]["high"] > spread["AS"]["reached_height_m"]["low"]
    assert isinstance(pair["AS"]["hdma_m_per_s"], float) and "hdma_m_per_s" in pair["change"]


def test_tables_and_report_show_the_intervals(seeded: tuple[Path, Path]) -> None:
    out, _ = seeded
    tables = (out / "tables.md").read_text()
    assert f"**Over {SEEDS} noise seeds: median [95 % interval] [controller: armswing]**" in tables
    assert "| Over the noise seeds |" in tables
    hdma = json.loads((out / "metrics.json").read_text())["profiles"]["armswing"]["spread"]
    entry = hdma["AS"]["hdma_m_per_s"]
    text = f"{entry['median']:.4g} [{entry['low']:.4g}, {entry['high']:.4g}]"
    assert f"| HDMA [m/s] | {text} |" in tables
    assert text in (out / "report.html").read_text()
    assert (out / "seeds_armswing.csv").is_file()


def test_a_second_compare_reuses_the_seeds(seeded: tuple[Path, Path]) -> None:
    out, config = seeded
    cells = sorted((out / "seeds" / "cells").glob("*.parquet"))
    assert len(cells) == 2 * SEEDS
    stamps = {c: c.stat().st_mtime_ns for c in cells}
    before = json.loads((out / "metrics.json").read_text())
    assert _compare(out, config) == 0
    assert {c: c.stat().st_mtime_ns for c in cells} == stamps
    assert json.loads((out / "metrics.json").read_text()) == before


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--seeds", "-1"], "--seeds must be an integer >= 0, got -1"),
        (["--noise-q", "-0.001"], "--noise-q must be a finite number >= 0, got -0.001"),
        (["--noise-q", "nan"], "--noise-q must be a finite number >= 0, got nan"),
        (["--noise-q", "0"], "--noise-q is 0: the seeds would be identical runs"),
        (["--profiles", "fast"], "--profiles: unknown profile 'fast'"),
        (["--profiles", "paper"], "--ablation flips switches of the armswing profile"),
    ],
)
def test_bad_seed_options_are_refused_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: list[str], message: str
) -> None:
    out = tmp_path / "never"
    assert main(["compare", "--out", str(out), *option]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
