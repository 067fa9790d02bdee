"""The table "What each extra task does": a switch that never acts says so in its row."""

from __future__ import annotations

import csv
import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from armswing.evaluation import evaluate_run, load_run, write_report
from armswing.evaluation.ablation import ablation_table, inactive_note, same_metrics
from armswing.evaluation.synthetic import paper_like_synthetic_jumps, write_synthetic_run

BOUND = "push_off_torso_bound"
NEVER = "never acts: the bound never engages (torso_bound_ticks 0 in AS and NAS)"
SAME = "every metric as with the profile as is"


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("ablation_runs")
    dirs = {}
    for scenario, jump in paper_like_synthetic_jumps().items():
        dirs[scenario] = root / scenario
        write_synthetic_run(dirs[scenario], jump)
    return dirs


def _with_ticks(runs: dict[str, Path], root: Path, ticks: int) -> dict[str, Path]:
    """A copy of the pair whose run.json says the torso bound acted ``ticks`` ticks."""
    out = {}
    for scenario, d in runs.items():
        out[scenario] = root / f"{scenario}_{ticks}"
        shutil.copytree(d, out[scenario])
        meta = json.loads((out[scenario] / "run.json").read_text())
        meta["result"]["torso_bound_ticks"] = ticks
        meta.setdefault("controller", {})["switches"] = {BOUND: True, "flight_posture": True}
        (out[scenario] / "run.json").write_text(json.dumps(meta))
    return out


def test_a_switch_is_inactive_when_its_count_is_zero_where_it_was_on(
    runs: dict[str, Path],
) -> None:
    base = {s: evaluate_run(load_run(d)) for s, d in runs.items()}
    moved = {s: replace(r, values={**r.values, "hdma_m_per_s": 1.0}) for s, r in base.items()}
    assert same_metrics(base, base) and not same_metrics(base, moved)
    zero = {"AS": {"torso_bound_ticks": 0}, "NAS": {"torso_bound_ticks": 0}}
    acted = {"AS": {"torso_bound_ticks": 0}, "NAS": {"torso_bound_ticks": 3}}
    assert inactive_note(BOUND, base, base, zero) == f"{NEVER}; {SAME}"
    assert inactive_note(BOUND, base, moved, zero) == NEVER
    assert inactive_note(BOUND, base, moved, acted) == ""
    assert inactive_note(BOUND, base, base, acted) == f"no effect: {SAME}"
    assert inactive_note("flight_posture", base, moved, zero) == ""  # no count of its own
    # the count read is that of the runs where the switch was on: the profile's when it is
    # on by default, the flipped runs' when it is off
    activity = {"": zero, BOUND: acted}
    on = ablation_table(base, {BOUND: moved}, {BOUND: True}, activity)
    off = ablation_table(base, {BOUND: moved}, {BOUND: False}, activity)
    assert on.rows[1][1] == "on -> off" and on.rows[1][-1] == NEVER
    assert off.rows[1][1] == "off -> on" and off.rows[1][-1] == ""
    assert on.columns[-1] == "Note" and on.rows[0][-1] == ""


def test_the_report_says_the_bound_never_acts(runs: dict[str, Path], tmp_path: Path) -> None:
    """The synthetic pair stands for the profile and for the flipped runs alike: the flipped
    row gives the profile's numbers, and the row says why."""
    base = _with_ticks(runs, tmp_path, 0)
    out = tmp_path / "report"
    write_report(
        {"armswing": base},
        out,
        None,
        ablation={BOUND: base, "flight_posture": _with_ticks(runs, tmp_path / "x", 5)},
    )
    with (out / "ablation.csv").open() as f:
        rows = {r["Switch"]: r for r in csv.DictReader(f)}
    assert rows[BOUND]["Flipped"] == "on -> off"
    assert rows[BOUND]["Note"] == f"{NEVER}; {SAME}"
    assert rows["flight_posture"]["Note"] == f"no effect: {SAME}"  # no count of its own
    numbers = [k for k in rows[BOUND] if k not in ("Switch", "Flipped", "Note")]
    assert [rows[BOUND][k] for k in numbers] == [rows["armswing profile as is"][k] for k in numbers]
    page = (out / "report.html").read_text()
    assert f"{NEVER}; {SAME}" in page
