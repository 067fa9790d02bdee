"""The seeds' intervals (:mod:`armswing.evaluation.intervals`), the spread of a profile's
rows (:mod:`armswing.evaluation.spread`) and the claims' "no clear difference", on
synthetic numbers with closed-form answers."""

from __future__ import annotations

import csv
import io
import json
import math

import pytest

from armswing.evaluation.claims import (
    Claim,
    claims_table,
    disagreements,
    with_seeds,
)
from armswing.evaluation.intervals import (
    NO_CLEAR_DIFFERENCE,
    Interval,
    difference_verdict,
    paired_differences,
    paired_relative_changes,
    seed_interval,
)
from armswing.evaluation.report import with_spread_json
from armswing.evaluation.spread import SeedsSetup, profile_spread, spread_table


def test_five_seeds_give_the_median_and_the_smallest_and_largest_value() -> None:
    assert seed_interval([4.0, 2.0, 5.0, 1.0, 3.0]) == Interval(3.0, 1.0, 5.0, 5)


def test_the_bounds_are_the_type1_quantiles_of_many_seeds() -> None:
    # 100 values 1..100: 2.5 % -> the 3rd smallest (ceil(2.5)), 97.5 % -> the 98th
    interval = seed_interval([float(v) for v in range(100, 0, -1)])
    assert interval == Interval(50.5, 3.0, 98.0, 100)
    # 40 values: 2.5 % of 40 is exactly 1 -> the smallest; 97.5 % -> the 39th
    assert seed_interval([float(v) for v in range(1, 41)]) == Interval(20.5, 1.0, 39.0, 40)


def test_constant_values_give_a_zero_width_interval_and_non_finite_are_left_out() -> None:
    assert seed_interval([0.25, 0.25, math.nan, 0.25]) == Interval(0.25, 0.25, 0.25, 3)
    empty = seed_interval([math.nan])
    assert empty.n == 0 and math.isnan(empty.median) and empty.contains_zero()
    with pytest.raises(ValueError, match=r"interval level must be in \(0, 1\), got 1.5"):
        seed_interval([1.0], level=1.5)


def test_a_paired_constant_offset_is_a_zero_width_interval_at_that_offset() -> None:
    nas = {0: 1.0, 1: 5.0, 2: -3.0, 3: 10.0, 4: 0.5}
    as_ = {k: v + 0.125 for k, v in nas.items()}
    assert seed_interval(paired_differences(as_, nas)) == Interval(0.125, 0.125, 0.125, 5)
    # unpaired, the same numbers would spread over [-3.125, 9.875]: pairing removes it


def test_pairs_need_both_seeds_and_relative_changes_skip_a_zero_nas() -> None:
    as_ = {0: 2.0, 1: 3.0, 2: 4.0, 5: 1.0}
    nas = {0: 1.0, 1: 0.0, 2: -2.0, 3: 7.0}
    assert paired_differences(as_, nas) == [1.0, 3.0, 6.0]
    assert paired_relative_changes(as_, nas) == [1.0, 3.0]


def test_an_interval_holding_zero_is_no_clear_difference() -> None:
    assert difference_verdict(Interval(0.1, -0.01, 0.2, 5)) == NO_CLEAR_DIFFERENCE
    assert difference_verdict(Interval(0.0, 0.0, 0.2, 5)) == NO_CLEAR_DIFFERENCE
    assert difference_verdict(Interval(0.1, 0.01, 0.2, 5)) == "AS higher"
    assert difference_verdict(Interval(-0.1, -0.2, -0.01, 5)) == "AS lower"
    assert Interval(0.294, 0.291, 0.297, 5).text(3) == "0.294 [0.291, 0.297]"


def _rows() -> list[dict]:
    """Five seeds per scenario; NAS seed 4 fell; AS hdma = 1.0 + k/100, NAS = 0.9 + k/100."""
    rows = []
    for k in range(5):
        rows.append({"scenario": "AS", "seed": k, "status": "ok", "hdma_m_per_s": 1.0 + k / 100})
        rows.append(
            {
                "scenario": "NAS",
                "seed": k,
                "status": "fell" if k == 4 else "ok",
                "hdma_m_per_s": 0.9 + k / 100,
            }
        )
    # stabilization time: AS - NAS = -0.25, +0.5, +0.25, +0.25 (seed 4 out): holds 0
    times = (1.0, 1.25, 1.5, 1.0, 1.25, 1.0, 1.0, 0.75, 0.5, 9.0)  # AS 0, NAS 0, AS 1, ...
    for r, t in zip(rows, times, strict=True):
        r["stabilization_time_s"] = t
        r["energy_total_j"] = 11.0 if r["scenario"] == "AS" else 10.0  # AS + 10 % every seed
    return rows


def test_a_profile_spread_leaves_failed_seeds_out_and_counts_them() -> None:
    spread = profile_spread(_rows(), ["hdma_m_per_s", "stabilization_time_s"])
    assert spread.seeds == (0, 1, 2, 3, 4)
    assert spread.scenarios["AS"]["hdma_m_per_s"] == Interval(1.02, 1.0, 1.04, 5)
    nas = spread.scenarios["NAS"]["hdma_m_per_s"]
    assert (nas.median, nas.low, nas.high, nas.n) == pytest.approx((0.915, 0.9, 0.93, 4))
    diff = spread.difference["hdma_m_per_s"]
    assert (diff.median, diff.low, diff.high, diff.n) == pytest.approx((0.1, 0.1, 0.1, 4))
    change = spread.change["hdma_m_per_s"]
    assert change.n == 4 and change.low == pytest.approx(0.1 / 0.93)
    assert change.high == pytest.approx(0.1 / 0.9)
    stab = spread.difference["stabilization_time_s"]
    assert stab == Interval(0.25, -0.25, 0.5, 4)
    assert spread.failed == {"AS": {}, "NAS": {4: "fell"}}
    document = spread.to_dict()
    assert document["failed"] == {"AS": {}, "NAS": {"4": "fell"}}
    assert document["difference"]["hdma_m_per_s"]["n"] == 4
    with pytest.raises(ValueError, match="two rows of scenario AS and seed 0"):
        profile_spread([*_rows(), _rows()[0]], ["hdma_m_per_s"])


def _claims() -> list[Claim]:
    return [
        Claim("Agility: HDMA of AS about 10 % higher", "+10 %", "+11 %", True, True),
        Claim("Stability: stabilization time of AS reduced", "factor 2", "factor 1.1", True, False),
        Claim("Energy: total joint work of AS reduced", "-20 %", "-1 %", True, False),
    ]


def test_the_claims_table_says_no_clear_difference_where_the_interval_holds_zero() -> None:
    spread = profile_spread(_rows(), ["hdma_m_per_s", "stabilization_time_s", "energy_total_j"])
    claims = with_seeds(_claims(), spread)
    rows = list(csv.DictReader(io.StringIO(claims_table(claims, "armswing").csv())))
    hdma, stab, energy = rows
    # HDMA: +10.8 % to +11.1 % over the 4 pairs, clear of 0: the nominal verdict stays
    assert hdma["Direction agrees"] == "yes"
    assert hdma["Over the noise seeds"].endswith("n = 4: AS higher")
    # stabilization time: AS - NAS in [-0.25, +0.5] s holds 0
    assert stab["Direction agrees"] == NO_CLEAR_DIFFERENCE
    assert stab["Over the noise seeds"] == (
        f"AS - NAS +0.25 [-0.25, +0.5] s, n = 4: {NO_CLEAR_DIFFERENCE}"
    )
    # energy: +10 % in every pair, clear of 0 and against the paper, whatever the nominal run
    assert energy["Direction agrees"] == "NO"
    assert energy["Over the noise seeds"] == "AS vs NAS +10 [+10, +10] %, n = 4: AS higher"
    assert [d for d in disagreements(claims) if NO_CLEAR_DIFFERENCE in d] == [
        "Over the noise seeds 'Stability: stabilization time of AS reduced' shows no clear "
        f"difference: {stab['Over the noise seeds']} (the nominal run gives factor 1.1)."
    ]
    # without seeds: no extra column, the nominal verdicts
    plain = list(csv.DictReader(io.StringIO(claims_table(_claims()).csv())))
    assert "Over the noise seeds" not in plain[0] and plain[1]["Direction agrees"] == "yes"


def test_metrics_json_gets_the_spread_beside_the_nominal_values() -> None:
    spread = profile_spread(_rows(), ["hdma_m_per_s"])
    setup = SeedsSetup(5, {"joint_position_rad": 1e-4, "joint_velocity_rad_s": 0.0})
    nominal = json.dumps({"profiles": {"armswing": {"AS": {"hdma_m_per_s": 1.01}}}})
    doc = json.loads(with_spread_json(nominal, {"armswing": spread}, setup))
    assert doc["profiles"]["armswing"]["AS"] == {"hdma_m_per_s": 1.01}
    entry = doc["profiles"]["armswing"]["spread"]
    assert entry["AS"]["hdma_m_per_s"] == {"median": 1.02, "low": 1.0, "high": 1.04, "n": 5}
    assert doc["seeds"]["n_seeds"] == 5 and doc["seeds"]["noise"]["joint_position_rad"] == 1e-4
    table = spread_table(spread, setup, "armswing")
    hdma = table.rows[0]
    assert hdma[:4] == ("HDMA [m/s]", "1.02 [1, 1.04]", "0.915 [0.9, 0.93]", "+0.1 [+0.1, +0.1]")
    assert hdma[5:] == ("5, 4, 4", "AS higher")
    assert "NAS seed 4: fell" in table.notes[2]
