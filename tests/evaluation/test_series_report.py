"""The jump-series evaluation: per-jump figures with closed forms, and its page in Chromium."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from armswing.cli import main
from armswing.evaluation.series_report import as_minus_nas, base_yaw_rad, jump_energy_j
from armswing.experiment.config import JumpConfig
from armswing.experiment.run_log import Run
from armswing.experiment.runner import save_outcome
from armswing.experiment.series import SeriesRun
from browser_check import check_page

pytestmark = pytest.mark.xdist_group("series")


def test_base_yaw_of_a_quaternion_about_z() -> None:
    yaw = np.array([-2.5, -0.3, 0.0, 0.7, 3.0])
    q = np.stack([np.zeros(5), np.zeros(5), np.sin(yaw / 2), np.cos(yaw / 2)])
    np.testing.assert_allclose(base_yaw_rad(*q), yaw, atol=1e-12)


def test_the_energy_of_each_jump_is_its_rows_work() -> None:
    t = np.arange(0.0, 1.0, 0.001)
    index = np.where(t < 0.4, 1, 2)
    columns = {
        "time_s": t,
        "jump_index": index.astype(float),
        "tau_a_nm": np.full(t.size, 3.0),
        "qd_a_rad_s": np.where(t < 0.4, 2.0, -1.0),
    }
    run = Run(columns=columns, metadata={"joint_names": ["a"], "scenario": "AS"})
    energy = jump_energy_j(run)
    assert energy[1] == pytest.approx(6.0 * (0.399 - 0.0))  # |3 * 2| over rows 0..399
    assert energy[2] == pytest.approx(3.0 * (0.999 - 0.4))


def test_as_minus_nas_pairs_the_jumps_both_reached() -> None:
    a = {
        "jumps": [
            {
                "jump": k,
                "height_m": 0.1 * k,
                "distance_m": 0.1,
                "hdma_m_per_s": 0.3,
                "energy_j": 10.0,
            }
            for k in (1, 2, 3)
        ]
    }
    n = {
        "jumps": [
            {
                "jump": k,
                "height_m": 0.05 * k,
                "distance_m": 0.2,
                "hdma_m_per_s": 0.1,
                "energy_j": 4.0,
            }
            for k in (1, 2)
        ]
    }
    diff = as_minus_nas(a, n)
    assert [d["jump"] for d in diff] == [1, 2]
    assert diff[1]["height_m"] == pytest.approx(0.1) and diff[0]["distance_m"] == pytest.approx(
        -0.1
    )


def test_the_series_report_of_two_short_series(tmp_path: Path) -> None:
    config = {
        "height_m": 0.10,
        "distance_m": 0.10,
        "jump_count": 2,
        "stand_s": 0.05,
        "crouch_s": 0.4,
        "settle_s": 0.05,
        "timeout_after_touchdown_s": 1.0,
    }
    dirs = {}
    for scenario in ("AS", "NAS"):
        outcome = SeriesRun(JumpConfig(scenario=scenario, **config)).run()
        dirs[scenario] = save_outcome(outcome, tmp_path / scenario)
    out = tmp_path / "report"
    assert (
        main(
            [
                "series-report",
                "--as",
                str(dirs["AS"]),
                "--nas",
                str(dirs["NAS"]),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    doc = json.loads((out / "series.json").read_text())
    for scenario in ("AS", "NAS"):
        meta = json.loads((dirs[scenario] / "run.json").read_text())
        got = doc["series"][scenario]["jumps"]
        assert [j["jump"] for j in got] == [j["jump"] for j in meta["series"]["jumps"]]
        for j, m in zip(got, meta["series"]["jumps"], strict=True):
            assert j["height_error_m"] == pytest.approx(m["height_m"] - 0.10)
            assert j["energy_j"] > 0.0
    check = check_page(out / "report.html", tmp_path / "report.png")
    assert check.broken_images == () and check.console_errors == ()
    assert check.title == "armswing: jump series"
    # the first table is the answer: jump by jump, AS, NAS and AS - NAS
    (caption,), header, *rows = check.first_table
    assert caption.startswith("Jump by jump: AS vs NAS")
    for label in ("height [m]", "distance [m]", "HDMA [m/s]", "joint work [J]"):
        assert [f"AS {label}", f"NAS {label}", f"AS - NAS {label}"] == [
            h for h in header if h.endswith(label)
        ]
    jumps = {j["jump"]: j for j in doc["as_minus_nas"]}
    assert sorted(jumps) == [int(r[0]) for r in rows if int(r[0]) in jumps]
    for r in rows:
        if int(r[0]) not in jumps:
            assert "-" in r  # a jump one series did not reach
            continue
        d, cell = jumps[int(r[0])], dict(zip(header, r, strict=True))
        assert cell["AS - NAS height [m]"] == f"{d['height_m']:+.3f}"
        assert cell["AS - NAS distance [m]"] == f"{d['distance_m']:+.3f}"
        assert cell["AS - NAS joint work [J]"] == f"{d['energy_j']:+.1f}"
        as_jump = doc["series"]["AS"]["jumps"][int(r[0]) - 1]
        assert cell["AS height [m]"] == f"{as_jump['height_m']:.3f}"
    assert main(["series-report", "--as", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
