"""The headline table: nominal values with the seeds' intervals, a failed run's status in
place of its metrics, "no clear difference" where the AS - NAS interval contains 0; and the
README's table is the one the reference run's metrics.json gives."""

from __future__ import annotations

from pathlib import Path

import pytest

from armswing.evaluation.headline import (
    BEGIN,
    END,
    HEADLINE_ROWS,
    change_cell,
    headline_markdown,
    headline_subset,
    readme_block,
    reference_table,
    replace_block,
    scenario_cell,
)

REPO = Path(__file__).resolve().parents[2]
HDMA = HEADLINE_ROWS[0]
ARMS = next(row for row in HEADLINE_ROWS if row.key == "energy_arms_j")


def _interval(median: float, low: float, high: float, n: int = 5) -> dict[str, float]:
    return {"median": median, "low": low, "high": high, "n": n}


def _pair(difference: tuple[float, float], status: dict[str, str] | None = None) -> dict:
    return {
        "AS": {"hdma_m_per_s": 0.3},
        "NAS": {"hdma_m_per_s": 0.25},
        "status": status or {"AS": "ok", "NAS": "ok"},
        "change": {"hdma_m_per_s": 0.2},
        "spread": {
            "AS": {"hdma_m_per_s": _interval(0.3, 0.29, 0.31)},
            "NAS": {"hdma_m_per_s": _interval(0.25, 0.24, 0.26)},
            "difference": {"hdma_m_per_s": _interval(0.05, *difference)},
            "change": {"hdma_m_per_s": _interval(0.2, 0.1, 0.3)},
        },
    }


def test_a_cell_is_the_nominal_value_and_the_seeds_interval() -> None:
    assert scenario_cell(_pair((0.01, 0.07)), "AS", "hdma_m_per_s", 3) == "0.300 [0.290, 0.310]"


def test_a_difference_whose_interval_contains_zero_is_no_clear_difference() -> None:
    assert change_cell(_pair((0.01, 0.07)), HDMA) == "+20.0 % (seeds: [+10.0, +30.0] %)"
    assert change_cell(_pair((-0.01, 0.07)), HDMA).endswith("no clear difference")
    assert change_cell(_pair((0.0, 0.07)), HDMA).endswith("no clear difference")


def test_a_difference_row_gives_as_minus_nas_in_its_unit() -> None:
    pair = {
        "AS": {"energy_arms_j": 26.5},
        "NAS": {"energy_arms_j": 0.1},
        "status": {"AS": "ok", "NAS": "ok"},
        "spread": {
            "difference": {"energy_arms_j": _interval(26.0, 24.5, 28.0)},
            "change": {"energy_arms_j": _interval(260.0, 245.0, 280.0)},
        },
    }
    assert change_cell(pair, ARMS) == "+26.4 J (seeds: [+24.5, +28.0] J)"


def test_an_extra_group_comes_after_the_profiles() -> None:
    table = headline_markdown(
        {"profiles": {"armswing": _pair((0.01, 0.07))}}, {"`paper`, tuned": _pair((-0.01, 0.0))}
    )
    header = table.splitlines()[0]
    assert header.index("`armswing` AS") < header.index("`paper`, tuned AS")
    assert table.splitlines()[2].count("no clear difference") == 1  # the tuned group's


def test_the_subset_gives_the_same_table() -> None:
    metrics = {"profiles": {"armswing": _pair((0.01, 0.07)), "paper": _pair((-0.01, 0.07))}}
    metrics["profiles"]["armswing"]["AS"]["tlse_vx_sum_m_per_s"] = 3.0  # not a headline key
    subset = headline_subset(metrics)
    assert headline_markdown(subset) == headline_markdown(metrics)
    assert "tlse_vx_sum_m_per_s" not in subset["profiles"]["armswing"]["AS"]


def test_a_failed_run_shows_its_status_and_no_metric() -> None:
    pair = _pair((0.01, 0.07), {"AS": "ok", "NAS": "fell"})
    assert scenario_cell(pair, "NAS", "hdma_m_per_s", 3) == "fell"
    assert change_cell(pair, HDMA) == "n/a: NAS fell"
    table = headline_markdown({"profiles": {"paper": pair}})
    assert "0.250" not in table  # the fallen run's HDMA appears nowhere


def test_the_table_has_a_row_per_headline_metric_and_the_block_round_trips() -> None:
    table = headline_markdown({"profiles": {"armswing": _pair((0.01, 0.07))}})
    assert len(table.strip().splitlines()) == 2 + len(HEADLINE_ROWS)
    text = f"intro\n{BEGIN}\nold table\n{END}\noutro\n"
    new = replace_block(text, table)
    assert readme_block(new) == table and new.startswith("intro\n") and new.endswith("outro\n")
    with pytest.raises(ValueError, match="expected one block"):
        replace_block("no markers", table)


def test_the_readme_table_is_the_reference_runs() -> None:
    """README.md's headline table is generated from docs/reference/metrics.json (the
    reference ``make demo`` run, and the `paper` profile's best tuning where present):
    regenerate it with ``python -m armswing.evaluation.headline docs/reference --readme
    README.md``."""
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert readme_block(readme) == reference_table(REPO / "docs" / "reference")
