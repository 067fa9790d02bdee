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


def _readme_rows() -> tuple[list[str], dict[str, list[str]]]:
    """The README table's header and its rows by label."""
    block = readme_block((REPO / "README.md").read_text(encoding="utf-8"))
    lines = [line for line in block.splitlines() if line.startswith("|")]
    split = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines]
    return split[0], {cells[0]: cells for cells in split[2:]}


def _value_and_interval(cell: str) -> tuple[float, float, float]:
    """``"0.138 [0.137, 0.140]"`` -> (0.138, 0.137, 0.140)."""
    nominal, interval = cell.split(" [")
    low, high = interval.rstrip("]").split(", ")
    return float(nominal), float(low), float(high)


def test_the_readme_table_is_the_reference_run_within_the_margin_checks_spread() -> None:
    """The README's reached height and distance of the `armswing` profile (the margin
    check's controller) are the reference run's (docs/reference/metrics.json) to the
    printed digit, and they and their seeds' ranges lie within what the margin check
    measured of the same jumps (docs/reference/margins.json: nominal, 5 noise seeds and
    3 OpenBLAS kernels), the printed rounding aside; the reference run's own values are
    the margin check's nominal ones within its spread."""
    import json

    metrics = json.loads((REPO / "docs/reference/metrics.json").read_text())["profiles"]
    margins = json.loads((REPO / "docs/reference/margins.json").read_text())
    header, rows = _readme_rows()
    checked = 0
    for scenario in ("AS", "NAS"):
        measured = margins["jumps"][f"purple {scenario}"]
        nominal_run = next(
            r
            for r in margins["runs"]
            if r["jump"] == f"purple {scenario}" and r["variant"] == "nominal"
        )
        for label, key, part in (
            ("reached height [m]", "reached_height_m", "height"),
            ("distance [m]", "distance_m", "distance"),
        ):
            row = rows[label]
            decimals = len(row[1].split(" ")[0].split(".")[1])
            half_digit = 0.5 * 10.0**-decimals + 1e-12
            cell = row[header.index(f"`armswing` {scenario}")]
            nominal, low, high = _value_and_interval(cell)
            reference = metrics["armswing"][scenario][key]
            assert abs(nominal - reference) <= half_digit, (scenario, label)
            lowest, highest = measured[f"{part}_min_m"], measured[f"{part}_max_m"]
            for value in (nominal, low, high):
                assert lowest - half_digit <= value <= highest + half_digit, (scenario, label)
            assert high - low <= measured[f"{part}_spread_m"] + 2 * half_digit
            margin_nominal = nominal_run["height_m" if part == "height" else "distance_m"]
            assert abs(reference - margin_nominal) <= measured[f"{part}_spread_m"]
            checked += 1
    assert checked == 4


def test_the_readme_prose_quotes_numbers_of_its_table() -> None:
    """Every decimal number of the paragraph under the headline table, up to the part on
    the per-extra-task table, is a number of the table (so it changes with it)."""
    import re

    readme = (REPO / "README.md").read_text(encoding="utf-8")
    table = readme_block(readme)
    prose = readme.split(END, 1)[1].split("The report says so claim by claim", 1)[0]
    numbers = re.findall(r"\d+\.\d+", prose)
    assert len(numbers) >= 14
    in_table = set(re.findall(r"\d+\.\d+", table))
    assert [n for n in numbers if n not in in_table] == []


def test_the_readme_counts_the_runs_of_make_demo() -> None:
    """4 nominal runs, two per extra-task switch, and 2 x 2 x N seeds' runs."""
    from armswing.sweep.seeds import DEFAULT_SEEDS
    from armswing.wbc.profiles import EXTRA_TASKS, PROFILES

    readme = (REPO / "README.md").read_text(encoding="utf-8")
    nominal, ablation = 2 * len(PROFILES), 2 * len(EXTRA_TASKS)
    total = nominal + ablation + 2 * len(PROFILES) * DEFAULT_SEEDS
    assert f"flipped ({ablation} short runs, two per switch" in readme
    assert f"In all `{nominal} + {ablation} + 4 N` runs ({total} with the defaults)" in readme
    assert f"default robot and target: {total} runs, about" in readme


def test_a_run_the_pair_lists_as_failed_shows_no_metric_though_its_status_says_ok() -> None:
    """A fall seen in the log (the pair's ``failed``) with a status of ok: still no number."""
    pair = {**_pair((0.01, 0.07)), "failed": ["NAS"]}
    assert scenario_cell(pair, "NAS", "hdma_m_per_s", 3) == "failed"
    assert scenario_cell(pair, "AS", "hdma_m_per_s", 3).startswith("0.300")
    assert change_cell(pair, HDMA) == "n/a: NAS failed"
    assert "0.250" not in headline_markdown({"profiles": {"armswing": pair}})
