"""``armswing compare`` end to end on real AS and NAS simulations of both profiles.

One real compare with videos and the per-extra-task runs writes every file of the report;
a second compare into another folder (fresh runs, no video, no ablation) gives the same
profile metrics byte for byte; a third call on the first folder reuses its runs. All without noise seeds (``--seeds 0``);
test_compare_seeds.py runs them.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from armswing.cli import main
from armswing.wbc.profiles import PROFILES
from browser_check import check_page

# one worker runs this module (its compare fixture is built once): see the Makefile's
# --dist loadgroup
pytestmark = pytest.mark.xdist_group("compare_end_to_end")

ABLATED = ("flight_torso_level", "landing_posture")  # two of the switches, to keep it short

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
    assert (
        main(["compare", "--out", str(out), "--ablation", ",".join(ABLATED), "--seeds", "0"]) == 0
    )
    return out


def test_compare_writes_every_file(compared: Path) -> None:
    for name in ("metrics.json", "tables.md", "report.html", "ablation.csv"):
        assert (compared / name).is_file(), name
    for profile in PROFILES:
        for table in ("table1_hdma", "table2_tlse", "table3_stabilization_time"):
            assert (compared / f"{table}_{profile}.csv").is_file(), (profile, table)
        for fig in FIGURES:
            for ext in ("png", "svg"):
                path = compared / "figures" / profile / f"{fig}.{ext}"
                assert path.stat().st_size > 1000, path
        for scenario in ("AS", "NAS"):
            for name in ("log.parquet", "run.json", "jump.mp4", "filmstrip.png"):
                assert (compared / profile / scenario / name).is_file(), (scenario, name)
    html = (compared / "report.html").read_text()
    assert "jump.mp4" in html and "filmstrip" in html
    assert html.count("claims against our runs [controller:") == 2
    assert "What each extra task does" in html
    ablation = (compared / "ablation.csv").read_text().splitlines()
    assert len(ablation) == 2 + len(ABLATED)  # header, the profile as is, one per switch
    assert [row.split(",")[0] for row in ablation[2:]] == list(ABLATED)


def test_metrics_are_the_simulation_with_units_in_the_keys(compared: Path) -> None:
    pair = json.loads((compared / "metrics.json").read_text())["profiles"]["armswing"]
    for scenario in ("AS", "NAS"):
        values = pair[scenario]
        run = json.loads((compared / "armswing" / scenario / "run.json").read_text())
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
    change = pair["change"]["hdma_m_per_s"]
    assert change == pytest.approx(
        pair["AS"]["hdma_m_per_s"] / pair["NAS"]["hdma_m_per_s"] - 1.0, rel=1e-6
    )


def test_each_profiles_failed_runs_are_those_whose_status_is_not_ok(compared: Path) -> None:
    """Whatever each run's status (the paper profile's AS comes to rest in some noise seeds
    and not in others, so which way its nominal run goes is not a property to test: a
    synthetic failed run is, in test_evaluation_report.py), a pair's ``failed`` lists the
    runs that are not ok, no change is computed from them, and the tables name them."""
    doc = json.loads((compared / "metrics.json").read_text())["profiles"]
    for profile, pair in doc.items():
        status = pair["status"]
        for scenario in ("AS", "NAS"):
            run = json.loads((compared / profile / scenario / "run.json").read_text())
            assert status[scenario] == run["result"]["status"], (profile, scenario)
        failed = [s for s in ("AS", "NAS") if status[s] != "ok"]
        assert pair["failed"] == failed, profile
        assert (pair["change"] == {}) == bool(failed), profile
        text = (compared / f"table1_hdma_{profile}.csv").read_text()
        for s in failed:
            assert f"{s} ({status[s].replace('_', ' ')})" in text, (profile, s)
    assert doc["armswing"]["failed"] == [] and doc["paper"]["status"]["NAS"] == "ok"


def test_metrics_json_is_the_same_for_fresh_runs(compared: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    assert (
        main(["compare", "--out", str(again), "--no-video", "--no-ablation", "--seeds", "0"]) == 0
    )
    first = json.loads((compared / "metrics.json").read_text())
    second = json.loads((again / "metrics.json").read_text())
    assert second["profiles"] == first["profiles"]


def test_compare_reuses_runs_with_the_same_config(compared: Path) -> None:
    runs = [compared / p / s / "log.parquet" for p in PROFILES for s in ("AS", "NAS")]
    runs += list((compared / "ablation").glob("*/*/log.parquet"))
    assert len(runs) == 4 + 2 * len(ABLATED)
    stamps = {r: r.stat().st_mtime_ns for r in runs}
    assert (
        main(["compare", "--out", str(compared), "--ablation", ",".join(ABLATED), "--seeds", "0"])
        == 0
    )
    assert {r: r.stat().st_mtime_ns for r in runs} == stamps


def test_the_two_profile_report_opens_in_headless_chromium(compared: Path, tmp_path: Path) -> None:
    """Fails (does not skip) when Chromium is missing: apt-get install -y chromium."""
    result = check_page(compared / "report.html", tmp_path / "report_screenshot.png")
    # per profile: Figs. 4-12 and the AS and NAS filmstrips
    assert len(result.images) == len(PROFILES) * (len(FIGURES) + 2)
    assert result.broken_images == ()
