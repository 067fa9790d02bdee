"""The sweep report's section "What can arm swing do?" (:mod:`armswing.sweep.reach_report`):
AS and NAS rows paired by their factors and seed, their differences and the planned ratio."""

from __future__ import annotations

import math

from armswing.sweep.reach_report import reach_pairs, reach_section


def _row(case: str, scenario: str, planned: float, arms_work: float) -> dict[str, object]:
    return {
        "case": case,
        "seed": None,
        "scenario": scenario,
        "status": "ok",
        "planned_highest_jump_m": planned,
        "reached_height_m": planned / 2,
        "takeoff_work_arms_j": arms_work,
        "energy_arms_j": None,  # a value the run did not give
    }


ROWS = [
    _row("a", "AS", 0.6, 5.0),
    _row("a", "NAS", 0.4, 1.0),
    _row("b", "AS", 0.3, 2.0),  # no NAS: not a pair
]


def test_rows_pair_by_factors_and_seed() -> None:
    pairs = reach_pairs(ROWS, ["case"])
    assert [p["case"] for p in pairs] == ["a"]
    (pair,) = pairs
    assert pair["planned_highest_jump_m"] == {"AS": 0.6, "NAS": 0.4}
    assert pair["takeoff_work_arms_j"] == {"AS": 5.0, "NAS": 1.0}
    assert math.isnan(pair["energy_arms_j"]["AS"])


def test_the_section_gives_the_ratio_and_the_differences() -> None:
    html = reach_section(ROWS, ["case"])
    assert html is not None and "What can arm swing do?" in html
    assert "<td>1.5</td>" in html.replace(' class=""', "")  # planned AS / NAS = 0.6 / 0.4
    assert "<td>4</td>" in html.replace(' class=""', "")  # push-off arms' work, AS - NAS
    assert reach_section([{k: v for k, v in ROWS[0].items() if "planned" not in k}], []) is None
