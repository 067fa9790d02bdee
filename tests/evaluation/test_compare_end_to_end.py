"""``armswing compare`` end to end on real AS and NAS simulations (issue: the report).

One real compare with videos writes every file of the report; a second compare into
another folder (fresh runs, no video) gives the same metrics.json byte for byte; a third
call on the first folder reuses its runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from armswing.cli import main

FIGURES = (
    "fig04_vx_jumping",
    "fig05_vz_jumping",
    "fig06_lower_limb_power",
    "fig07_arm_angles_jumping",
    "fig08_vx_landing",
    "fig09_vz_landing",
    "fig10_pitch_moment",
    "fig11_arm_angles_landing",
    "fig12_energy",
)


@pytest.fixture(scope="module")
def compared(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("compare") / "out"
    assert main(["compare", "--out", str(out)]) == 0
    return out


def test_compare_writes_every_file(compared: Path) -> None:
    for name in (
        "metrics.json",
        "tables.md",
        "report.html",
        "table1_hdma.csv",
        "table2_tlse.csv",
        "table3_stabilization_time.csv",
    ):
        assert (compared / name).is_file(), name
    for fig in FIGURES:
        for ext in ("png", "svg"):
            assert (compared / "figures" / f"{fig}.{ext}").stat().st_size > 1000, fig
    for scenario in ("AS", "NAS"):
        for name in ("log.parquet", "run.json", "jump.mp4", "filmstrip.png"):
            assert (compared / scenario / name).is_file(), (scenario, name)
    html = (compared / "report.html").read_text()
    assert "jump.mp4" in html and "filmstrip" in html


def test_metrics_are_the_simulation_with_units_in_the_keys(compared: Path) -> None:
    metrics = json.loads((compared / "metrics.json").read_text())
    for scenario in ("AS", "NAS"):
        values = metrics[scenario]
        run = json.loads((compared / scenario / "run.json").read_text())
        assert values["reached_height_m"] == pytest.approx(run["result"]["height_m"], abs=1e-9)
        assert values["distance_m"] == pytest.approx(run["result"]["distance_m"], abs=1e-9)
        for key in (
            "hdma_m_per_s",
            "stabilization_time_s",
            "energy_total_j",
            "energy_arms_j",
            "energy_legs_trunk_j",
        ):
            assert isinstance(values[key], float), key
        assert values["energy_total_j"] == pytest.approx(
            values["energy_arms_j"] + values["energy_legs_trunk_j"], rel=1e-9
        )
    change = metrics["relative_change_as_vs_nas"]["hdma_m_per_s"]
    assert change == pytest.approx(
        metrics["AS"]["hdma_m_per_s"] / metrics["NAS"]["hdma_m_per_s"] - 1.0, rel=1e-6
    )


def test_metrics_json_is_the_same_for_fresh_runs(compared: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    assert main(["compare", "--out", str(again), "--no-video"]) == 0
    assert (again / "metrics.json").read_bytes() == (compared / "metrics.json").read_bytes()


def test_compare_reuses_runs_with_the_same_config(compared: Path) -> None:
    stamps = {s: (compared / s / "log.parquet").stat().st_mtime_ns for s in ("AS", "NAS")}
    assert main(["compare", "--out", str(compared)]) == 0
    assert {s: (compared / s / "log.parquet").stat().st_mtime_ns for s in stamps} == stamps
