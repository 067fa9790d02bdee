"""The paper's controller over its tunings: ``[wbc]`` settings as sweep factors (on a log
scale too), refused by name when unknown, recorded in each cell's run.json; the tunings
summary of the sweep report on synthetic rows with known answers."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from armswing.errors import ConfigError
from armswing.experiment.config import load_jump_config
from armswing.sweep.engine import RESULTS_FILE, run_sweep
from armswing.sweep.spec import latin_hypercube, load_sweep_spec, sweep_spec_from_table
from armswing.sweep.tunings import (
    best_tuning,
    best_tuning_toml,
    claim_summaries,
    group_tunings,
    importance,
    is_tunings_sweep,
    outcome_fractions,
)
from armswing.sweep.tunings_report import tunings_report

pytestmark = pytest.mark.xdist_group("sweep")

STUDIES = Path(__file__).resolve().parents[2] / "studies"

SHORT_PAPER_BASE = """
[base.wbc]
profile = "paper"
[base.jump]
stand_s = 0.05
crouch_s = 0.4
settle_s = 0.05
timeout_after_touchdown_s = 0.5
record_after_rest_s = 0.0
height_m = 0.08
"""


def test_each_cell_records_the_wbc_values_it_was_given(tmp_path: Path) -> None:
    text = (
        '[sweep]\nname = "wbc_grid"\nscenarios = ["NAS"]\n'
        + SHORT_PAPER_BASE
        + '[factors]\n"wbc.landing.torso_level.weight" = [20.0, 45.0]\n"wbc.com.kp" = [160.0]\n'
    )
    spec = sweep_spec_from_table(tomllib.loads(text))
    assert len(spec.cells) == 2
    run_sweep(spec, tmp_path / "grid", workers=0, quiet=True, keep_runs=True)
    rows = {r["cell_id"]: r for r in pq.read_table(tmp_path / "grid" / RESULTS_FILE).to_pylist()}
    for cell in spec.cells:
        meta = json.loads((tmp_path / "grid" / "runs" / cell.cell_id / "run.json").read_text())
        weight = cell.factors["wbc.landing.torso_level.weight"]
        assert meta["config"]["wbc"] == {
            "landing": {"torso_level": {"weight": weight}},
            "com": {"kp": 160.0},
        }
        resolved = meta["config"]["wbc_resolved"]
        assert resolved["landing"]["config"]["torso_level"]["weight"] == weight
        assert resolved["flight"]["config"]["torso_level"]["weight"] == 30.0  # landing only
        for phase in ("stand", "jumping", "landing"):
            assert resolved[phase]["config"]["com"]["kp"] == 160.0  # every phase
        # Purple is the scaling's reference robot: the controller ran these very numbers.
        assert meta["controller"]["wbc"]["landing"]["torso_level"]["weight"] == weight
        assert meta["controller"]["wbc"]["jumping"]["com"]["kp"] == 160.0
        row = rows[cell.cell_id]
        assert row["wbc.landing.torso_level.weight"] == weight
        assert row["wbc.com.kp"] == 160.0
        assert row["status"] != "error", row["message"]


def test_an_unknown_wbc_setting_is_refused_by_name_before_anything_runs(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('[factors]\n"wbc.landing.torso_levle.weight" = [1.0, 2.0]\n')
    with pytest.raises(ConfigError) as info:
        load_sweep_spec(path)
    message = str(info.value)
    assert "'factors.wbc.landing.torso_levle.weight'" in message
    assert "'torso_levle' is not a setting of wbc.landing" in message
    assert "'torso_level'" in message and "\n" not in message
    out = tmp_path / "never"
    done = subprocess.run(
        [sys.executable, "-m", "armswing.cli", "sweep", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2 and "'torso_levle' is not a setting" in done.stderr
    assert not out.exists()
    for bad, says in [
        ("wbc.com.kpp", "'kpp' is not a setting of wbc.com; known there: ['kd', 'kp', 'weight']"),
        ("wbc.com", "wbc.com is a table; name one of its numbers"),
        ("wbc.jumping.com.kp.x", "wbc.jumping.com.kp is a number"),
    ]:
        with pytest.raises(ConfigError, match=r".*") as info:
            sweep_spec_from_table({"factors": {bad: [1.0]}})
        assert says in str(info.value)


def test_log_scale_lhs_puts_one_sample_in_each_log_stratum() -> None:
    n, low, high = 8, 1.0, 1000.0

    def spec(seed: int):
        return sweep_spec_from_table(
            {
                "sweep": {"design": "lhs", "samples": n, "sample_seed": seed, "scenarios": ["NAS"]},
                "factors": {
                    "wbc.landing.torso_level.weight": {"min": low, "max": high, "scale": "log"},
                    "height_m": {"min": 0.1, "max": 0.2},
                },
            }
        )

    values = [c.factors["wbc.landing.torso_level.weight"] for c in spec(3).cells]
    assert all(low <= v < high for v in values)
    strata = sorted(int(math.log(v / low) / math.log(high / low) * n) for v in values)
    assert strata == list(range(n))
    unit = latin_hypercube(n, 2, seed=3)
    expected = [math.exp(math.log(low) + u * (math.log(high) - math.log(low))) for u in unit[:, 0]]
    assert values == pytest.approx(expected, rel=1e-12)
    assert [c.config.phase_wbc("landing").config.torso_level.weight for c in spec(3).cells] == (
        pytest.approx(expected, rel=1e-12)
    )
    heights = [c.factors["height_m"] for c in spec(3).cells]  # the linear one stays linear
    assert heights == pytest.approx([0.1 + 0.1 * u for u in unit[:, 1]], rel=1e-12)
    assert values == [c.factors["wbc.landing.torso_level.weight"] for c in spec(3).cells]
    assert values != [c.factors["wbc.landing.torso_level.weight"] for c in spec(4).cells]
    for bad, says in [
        ({"min": 0.0, "max": 1.0, "scale": "log"}, "is on a log scale: min must be > 0"),
        ({"min": 1.0, "max": 2.0, "scale": "ln"}, "scale' must be one of ['linear', 'log']"),
    ]:
        with pytest.raises(ConfigError) as info:
            sweep_spec_from_table(
                {"sweep": {"design": "lhs", "samples": 2}, "factors": {"wbc.com.kp": bad}}
            )
        assert says in str(info.value)


# --------------------------------------------------------- the summary, on synthetic rows
FACTORS = ["wbc.com.kp", "wbc.landing.torso_level.weight"]
PAPER_WBC = {"profile": "paper", "landing": {"com": {"kd": 20.0}}}


def _metrics(hdma, stab, tlse, energy, legs, arms) -> dict:
    return {
        "hdma_m_per_s": hdma,
        "stabilization_time_sagittal_s": stab,
        "tlse_vx_sum_m_per_s": tlse,
        "tlse_vz_sum_m_per_s": tlse,
        "tlse_pitch_sum_n_m_s": tlse,
        "energy_total_j": energy,
        "energy_legs_trunk_j": legs,
        "energy_arms_j": arms,
    }


# Per tuning (kp, weight): per scenario, per seed (status, metrics).
TUNINGS = [
    (  # 0: both rest; every claim holds in direction and magnitude
        (10.0, 1.0),
        [("ok", _metrics(1.2, 0.4, 1.0, 7.0, 5.0, 3.0))] * 2,
        [("ok", _metrics(1.0, 1.0, 2.0, 10.0, 9.0, 1.0))] * 2,
    ),
    (  # 1: AS lands but one seed is not at rest; NAS rests
        (20.0, 2.0),
        [("ok", _metrics(1.0, 0.1, 1.0, 5.0, 4.0, 1.0)), ("not_at_rest", _metrics(*[1.0] * 6))],
        [("ok", _metrics(1.0, 0.2, 1.0, 5.0, 4.0, 1.0))] * 2,
    ),
    (  # 2: both rest; no claim holds (NAS's stabilization time 0.4 and 0.6 s: mean 0.5)
        (30.0, 3.0),
        [("ok", _metrics(1.0, 0.8, 3.0, 12.0, 9.0, 2.0))] * 2,
        [
            ("ok", _metrics(1.0, 0.4, 2.0, 10.0, 9.0, 1.0)),
            ("ok", _metrics(1.0, 0.6, 2.0, 10.0, 9.0, 1.0)),
        ],
    ),
    (  # 3: AS falls in one seed, NAS in both
        (40.0, 4.0),
        [("fell", _metrics(*[math.nan] * 6)), ("ok", _metrics(*[1.0] * 6))],
        [("fell", _metrics(*[math.nan] * 6))] * 2,
    ),
]


def _rows() -> list[dict]:
    rows = []
    for (kp, weight), as_runs, nas_runs in TUNINGS:
        for scenario, runs in (("AS", as_runs), ("NAS", nas_runs)):
            for seed, (status, metrics) in enumerate(runs):
                rows.append(
                    {
                        "cell_index": len(rows),
                        "scenario": scenario,
                        "seed": seed,
                        "status": status,
                        FACTORS[0]: kp,
                        FACTORS[1]: weight,
                        **{k: (None if math.isnan(v) else v) for k, v in metrics.items()},
                    }
                )
    return rows


def test_the_fractions_of_tunings_that_land_and_come_to_rest() -> None:
    tunings = group_tunings(_rows(), FACTORS)
    assert [t.factors[FACTORS[0]] for t in tunings] == [10.0, 20.0, 30.0, 40.0]
    f = outcome_fractions(tunings)
    assert (f.tunings, f.as_lands, f.nas_lands, f.both_land) == (4, 0.75, 0.75, 0.75)
    assert (f.as_rests, f.nas_rests, f.both_rest) == (0.5, 0.75, 0.5)
    # A tuning without its NAS rows (an unfinished sweep) is left out.
    partial = [r for r in _rows() if not (r["scenario"] == "NAS" and r[FACTORS[0]] == 40.0)]
    assert len(group_tunings(partial, FACTORS)) == 3


def test_the_claims_over_the_tunings_where_both_come_to_rest() -> None:
    by_key = {s.claim.key: s for s in claim_summaries(group_tunings(_rows(), FACTORS))}
    hdma = by_key["hdma_change"]  # tunings 0 and 2: +20 % and 0
    assert hdma.values.n == 2
    assert (hdma.values.minimum, hdma.values.median, hdma.values.maximum) == pytest.approx(
        (0.0, 0.1, 0.2)
    )
    assert (hdma.values.q1, hdma.values.q3) == pytest.approx((0.05, 0.15))
    assert (hdma.direction_fraction, hdma.magnitude_fraction) == (0.5, 0.5)
    ratio = by_key["stabilization_time_ratio"]  # 0.4 / 1.0 and 0.8 / 0.5
    assert (ratio.values.minimum, ratio.values.maximum) == pytest.approx((0.4, 1.6))
    assert (ratio.direction_fraction, ratio.magnitude_fraction) == (0.5, 0.5)
    for name in ("vx", "vz", "pitch"):  # -50 % and +50 %
        tlse = by_key[f"tlse_{name}_change"]
        assert (tlse.values.minimum, tlse.values.maximum) == pytest.approx((-0.5, 0.5))
        assert (tlse.direction_fraction, tlse.magnitude_fraction) == (0.5, None)
    energy = by_key["energy_change"]  # -30 % and +20 %
    assert (energy.values.minimum, energy.values.maximum) == pytest.approx((-0.3, 0.2))
    assert (energy.direction_fraction, energy.magnitude_fraction) == (0.5, 0.5)
    assert (by_key["legs_saved_j"].values.minimum, by_key["legs_saved_j"].values.maximum) == (
        0.0,
        4.0,
    )
    assert by_key["arms_spent_j"].values.median == pytest.approx(1.5)
    net = by_key["legs_saved_minus_arms_spent_j"]  # 4 - 2 and 0 - 1
    assert (net.values.minimum, net.values.maximum, net.direction_fraction) == (-1.0, 2.0, 0.5)


def test_importance_ranks_the_factors_by_the_difference_of_their_halves() -> None:
    tunings = group_tunings(_rows(), FACTORS)
    ranked = importance(tunings, FACTORS, "NAS lands")  # below 25: 2 of 2; above: 1 of 2
    assert [i.factor for i in ranked] == FACTORS  # a tie: by name
    first = ranked[0]
    assert (first.low_rate, first.high_rate, first.difference) == (1.0, 0.5, -0.5)
    assert (first.low_n, first.high_n) == (2, 2)
    rest = importance(tunings, FACTORS, "both come to rest")  # 1 of 2 either side
    assert [i.difference for i in rest] == [0.0, 0.0]


def test_the_best_tuning_and_its_jump_config_file(tmp_path: Path) -> None:
    tunings = group_tunings(_rows(), FACTORS)
    best = best_tuning(tunings)
    assert best is not None and best.factors == {FACTORS[0]: 30.0, FACTORS[1]: 3.0}
    # Ties on NAS go to the shorter AS; none at rest: none.
    tie = [r | {"stabilization_time_sagittal_s": 1.0} for r in _rows() if r["scenario"] == "NAS"]
    tie += [r for r in _rows() if r["scenario"] == "AS"]
    assert best_tuning(group_tunings(tie, FACTORS)).factors[FACTORS[0]] == 10.0
    assert best_tuning(group_tunings([r | {"status": "fell"} for r in _rows()], FACTORS)) is None
    path = tmp_path / "best.toml"
    text = best_tuning_toml(best, PAPER_WBC, "synthetic")
    assert "[wbc.landing]\n" not in text and "[wbc.landing.com]\nkd = 20.0\n" in text
    path.write_text(text)
    config = load_jump_config(path)
    assert config.controller == "paper"
    assert config.wbc == {
        "com": {"kp": 30.0},
        "landing": {"com": {"kd": 20.0}, "torso_level": {"weight": 3.0}},
    }
    landing = config.phase_wbc("landing").config
    assert (landing.torso_level.weight, landing.com.kp, landing.com.kd) == (3.0, 30.0, 20.0)


def test_the_report_section_shows_the_numbers(tmp_path: Path) -> None:
    assert is_tunings_sweep(FACTORS, PAPER_WBC)
    assert not is_tunings_sweep(FACTORS, {"profile": "armswing"})
    assert not is_tunings_sweep(["height_m"], PAPER_WBC)
    report = tunings_report(_rows(), FACTORS, PAPER_WBC, "synthetic", tmp_path)
    assert "The paper's controller, over every tuning" in report.html
    assert "<td>4</td><td>75%</td><td>75%</td><td>75%</td><td>50%</td><td>75%</td>" in report.html
    assert report.summary["fractions"]["both_rest"] == 0.5
    assert report.summary["best_tuning"]["factors"][FACTORS[0]] == 30.0
    assert report.best_toml is not None and report.figure is not None
    assert report.figure[0].is_file()


def test_the_studies_load_and_the_smoke_study_varies_the_full_studys_factors() -> None:
    full = load_sweep_spec(STUDIES / "paper_tunings.toml")
    smoke = load_sweep_spec(STUDIES / "paper_tunings_smoke.toml")
    assert (len(full.cells), len(smoke.cells)) == (1800, 40)
    assert full.factors == smoke.factors and full.base == smoke.base
    assert full.base.controller == "paper" and len(full.factors) == 19
    assert all(f.scale == "log" and f.low < f.high for f in full.factors)
    assert is_tunings_sweep(full.factor_names, {"profile": full.base.controller})
