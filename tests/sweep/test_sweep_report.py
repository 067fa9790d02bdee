"""The sweep report's maps on rows with a known answer, and its page in headless Chromium."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from armswing.cli import main
from armswing.cli.sweep_report import write_sweep_report
from armswing.sweep.report import (
    effect_map,
    factor_levels,
    one_factor_lines,
    paired_differences,
    success_rate,
)
from browser_check import check_page

FACTORS = ("arm_mass_scale", "controller")


def synthetic_rows() -> list[dict]:
    """AS - NAS in HDMA is 0.01 * arm_mass_scale under 'paper'; under 'armswing' it is
    +0.02 with seed 0 and -0.01 with seed 1 (mixed signs). One NAS jump fell."""
    rows = []
    for mass in (1.0, 2.0):
        for controller in ("paper", "armswing"):
            for seed in (0, 1):
                nas = 0.3
                effect = 0.01 * mass if controller == "paper" else 0.02 if seed == 0 else -0.01
                for scenario, value in (("AS", nas + effect), ("NAS", nas)):
                    fell = scenario == "NAS" and mass == 2.0 and controller == "paper" and seed == 1
                    rows.append(
                        {
                            "cell_index": len(rows),
                            "cell_id": f"c{len(rows):03d}",
                            "scenario": scenario,
                            "seed": seed,
                            "arm_mass_scale": mass,
                            "controller": controller,
                            "status": "fell" if fell else "ok",
                            "message": "",
                            "hdma_m_per_s": value,
                            "reached_height_m": 0.15 + (0.001 if scenario == "AS" else 0.0),
                        }
                    )
    return rows


def test_the_effect_map_pools_seeds_and_marks_mixed_signs() -> None:
    rows = synthetic_rows()
    pairs = paired_differences(rows, FACTORS, "hdma_m_per_s")
    assert len(pairs) == 7  # 8 pairs, one with a fallen NAS jump left out
    e = effect_map(rows, FACTORS, "hdma_m_per_s", "arm_mass_scale", "controller")
    assert e.x.labels == ("1", "2") and e.y.labels == ("armswing", "paper")
    np.testing.assert_allclose(e.mean[1], [0.01, 0.02])  # paper: 0.01 * mass
    np.testing.assert_allclose(e.mean[0], [0.005, 0.005])  # armswing: mean of +0.02, -0.01
    np.testing.assert_array_equal(e.count, [[2, 2], [2, 1]])
    np.testing.assert_array_equal(e.mixed, [[True, True], [False, False]])


def test_success_rate_and_one_factor_lines() -> None:
    rows = synthetic_rows()
    _xl, _yl, rate = success_rate(rows, "NAS", "arm_mass_scale", "controller")
    np.testing.assert_allclose(rate, [[1.0, 1.0], [1.0, 0.5]])
    _, rate_as = success_rate(rows, "AS", "arm_mass_scale", "controller")[1:]
    assert np.all(rate_as == 1.0)
    lines = one_factor_lines(rows, "arm_mass_scale", "reached_height_m")
    _levels, mean, std, _count = lines["AS"]
    np.testing.assert_allclose(mean, [0.151, 0.151])
    np.testing.assert_allclose(std, [0.0, 0.0], atol=1e-15)
    np.testing.assert_array_equal(lines["NAS"][3], [4, 3])


def test_continuous_factors_are_binned() -> None:
    rows = [{"h": 0.1 + 0.1 * k / 19} for k in range(20)]
    levels = factor_levels(rows, "h")
    assert len(levels.labels) == 5
    assert np.bincount(levels.index).tolist() == [4, 4, 4, 4, 4]


def test_the_report_page_loads_in_chromium(tmp_path: Path) -> None:
    sweep = tmp_path / "sweep"
    (sweep / "cells").mkdir(parents=True)
    rows = synthetic_rows()
    pq.write_table(pa.Table.from_pylist(rows), sweep / "cells" / "all.parquet")
    record = {"name": "synthetic", "factors": list(FACTORS), "cells": len(rows)}
    (sweep / "sweep.json").write_text(json.dumps(record))
    assert main(["sweep-report", str(sweep), "--quiet"]) == 0
    page = sweep / "report" / "report.html"
    effects = json.loads((sweep / "report" / "effects.json").read_text())
    hdma = next(e for e in effects["effects"] if e["metric"] == "hdma_m_per_s")
    assert hdma["pairs"] == 7
    assert hdma["mean_difference"] == pytest.approx(
        (0.01 + 0.01 + 0.02 + 0.02 - 0.01 - 0.01 + 0.02) / 7
    )
    check = check_page(page, tmp_path / "report.png")
    assert check.title == "armswing sweep: synthetic"
    assert check.broken_images == () and check.console_errors == ()
    assert len(check.images) >= 3  # HDMA and height maps, success rate, lines
    # the first table is the answer: where AS helps, over every pair
    (caption,), header, *table = check.first_table
    assert caption.startswith("Where arm swing helps")
    assert header == ("metric", "better is", "pairs", "mean AS - NAS", "AS better in")
    row = next(r for r in table if r[0] == "HDMA [m/s]")
    assert row == ("HDMA [m/s]", "higher", "7", f"{hdma['mean_difference']:+.4g}", "71%")
    assert hdma["as_better_fraction"] == pytest.approx(5 / 7)  # 2 of 7 pairs are -0.01
    pngs = sorted(p.name for p in (sweep / "report" / "figures").glob("*.png"))
    assert "effect_hdma_m_per_s.png" in pngs and "success_rate.png" in pngs


def test_a_directory_that_is_not_a_sweep_is_refused(tmp_path: Path, capsys) -> None:
    assert main(["sweep-report", str(tmp_path)]) == 2
    assert "is not a sweep directory: it has no sweep.json" in capsys.readouterr().err
    with pytest.raises(Exception, match="not a sweep directory"):
        write_sweep_report(tmp_path)


def test_cells_differing_only_by_seed_get_an_interval_per_factor_combination() -> None:
    from armswing.evaluation.intervals import NO_CLEAR_DIFFERENCE
    from armswing.sweep.seed_intervals import (
        combination_intervals,
        combinations_html,
        combinations_summary,
        has_seeds,
    )

    rows = synthetic_rows()
    assert has_seeds(rows, FACTORS)
    assert not has_seeds([r for r in rows if r["seed"] == 0], FACTORS)
    found = {
        (c.factors["arm_mass_scale"], c.factors["controller"]): c
        for c in combination_intervals(rows, FACTORS, "hdma_m_per_s")
    }
    assert len(found) == 4
    paper_1 = found[(1.0, "paper")]
    i = paper_1.interval
    assert (i.median, i.low, i.high, i.n) == pytest.approx((0.01, 0.01, 0.01, 2))
    assert paper_1.failed == 0
    paper_2 = found[(2.0, "paper")]  # seed 1's NAS fell: one pair left
    assert paper_2.interval.n == 1 and paper_2.failed == 1
    assert paper_2.interval.median == pytest.approx(0.02)
    mixed = found[(1.0, "armswing")].interval  # +0.02 and -0.01: holds 0
    assert (mixed.low, mixed.high, mixed.n) == pytest.approx((-0.01, 0.02, 2))
    summary = combinations_summary(rows, FACTORS, ["hdma_m_per_s"])
    verdicts = {(s["factors"]["arm_mass_scale"], s["factors"]["controller"]): s for s in summary}
    assert verdicts[(1.0, "armswing")]["verdict"] == NO_CLEAR_DIFFERENCE
    assert verdicts[(1.0, "paper")]["verdict"] == "AS higher"
    assert verdicts[(2.0, "paper")]["left_out"] == 1
    assert "0.01 [0.01, 0.01] (n = 2): AS higher" in combinations_html(
        rows, FACTORS, ["hdma_m_per_s"]
    )
