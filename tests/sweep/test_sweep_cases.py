"""A sweep's cases (named sets of factor values varied together) and its ``reach`` option:
each cell also gives the planned highest jump and the jump's take-off budget."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from armswing.errors import ConfigError
from armswing.sweep.cell import reach_columns
from armswing.sweep.engine import RESULTS_FILE, run_sweep
from armswing.sweep.spec import sweep_spec_from_table
from short_jumps import SHORT_BASE

pytestmark = pytest.mark.xdist_group("sweep")

CASES = """
[sweep]
scenarios = ["AS", "NAS"]
[factors]
planner = ["fslip"]
case = [
  { name = "purple x2", robot = "purple", arm_mass_scale = 2.0 },
  { name = "minibiped", robot = "minibiped", height_m = 0.08, distance_m = 0.05 },
]
"""


def test_cases_vary_their_factors_together_and_rows_name_them() -> None:
    spec = sweep_spec_from_table(tomllib.loads(CASES))
    assert len(spec.cells) == 4  # 2 cases x 1 planner x AS/NAS
    by_case = {(c.factors["case"], c.scenario): c.config for c in spec.cells}
    purple, mini = by_case[("purple x2", "AS")], by_case[("minibiped", "NAS")]
    assert (purple.robot, purple.arm_mass_scale, purple.height_m) == ("purple", 2.0, 0.15)
    assert (mini.robot, mini.height_m, mini.distance_m, mini.arm_mass_scale) == (
        "minibiped",
        0.08,
        0.05,
        1.0,
    )
    assert {c.factors["planner"] for c in spec.cells} == {"fslip"}
    assert not any(c.reach for c in spec.cells)


@pytest.mark.parametrize(
    ("cases", "message"),
    [
        ("case = [{ robot = 'purple' }]", r"each case is a table with a 'name'"),
        ("case = [{ name = 'a' }, { name = 'a' }]", r"names the case 'a' twice"),
        ("case = [{ name = 'a', heigth_m = 0.1 }]", r"case 'a' sets 'heigth_m', not a factor"),
        ("case = []", r"must be a non-empty list of tables"),
        ("case = [{ name = 'a', height_m = 'high' }]", r"cell \{'case': 'a'\}.*height_m"),
    ],
)
def test_bad_cases_are_refused_in_one_line(cases: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message) as info:
        sweep_spec_from_table(tomllib.loads(f"[factors]\n{cases}\n"))
    assert "\n" not in str(info.value)


def test_reach_must_be_a_boolean_and_makes_other_cells() -> None:
    with pytest.raises(ConfigError, match=r"'sweep.reach' must be true or false"):
        sweep_spec_from_table(tomllib.loads("[sweep]\nreach = 1\n"))
    plain = sweep_spec_from_table(tomllib.loads("[sweep]\nscenarios = ['AS']\n"))
    reach = sweep_spec_from_table(tomllib.loads("[sweep]\nscenarios = ['AS']\nreach = true\n"))
    assert reach.cells[0].reach and not plain.cells[0].reach
    assert reach.cells[0].config == plain.cells[0].config
    assert reach.cells[0].cell_id != plain.cells[0].cell_id  # its row has more columns


def test_a_reach_cell_gives_the_planned_highest_jump_and_the_budget(tmp_path: Path) -> None:
    text = """
[sweep]
name = "reach"
scenarios = ["NAS"]
reach = true
"""
    text += SHORT_BASE + "height_m = 0.08\n"
    spec = sweep_spec_from_table(tomllib.loads(text))
    run_sweep(spec, tmp_path / "reach", workers=0, quiet=True)
    row = pq.read_table(tmp_path / "reach" / RESULTS_FILE).to_pylist()[0]
    assert set(reach_columns()) <= set(row)
    # The F-SLIP planner's NAS reach for Purple at d = 0.1 m (armswing robot reach: 0.324 m),
    # above the 0.08 m this cell jumps.
    assert row["planned_highest_jump_m"] == pytest.approx(0.324, abs=0.01)
    assert row["takeoff_apex_m"] == pytest.approx(
        row["takeoff_takeoff_height_m"] + row["takeoff_speed_height_m"]
    )
    assert row["takeoff_apex_m"] == pytest.approx(row["reached_height_m"], abs=0.01)


def test_the_optimal_arm_swing_study_loads_its_cases_and_planners() -> None:
    from armswing.sweep.spec import load_sweep_spec

    spec = load_sweep_spec(Path(__file__).resolve().parents[2] / "studies/optimal_arm_swing.toml")
    assert spec.reach and len(spec.cells) == 5 * 2 * 2
    configs = {(c.factors["case"], c.factors["planner"], c.scenario): c.config for c in spec.cells}
    heavy = configs[("purple arms x3", "wholebody", "AS")]
    assert (heavy.robot, heavy.arm_mass_scale, heavy.planner) == ("purple", 3.0, "wholebody")
    assert configs[("icub", "fslip", "NAS")].distance_m == 0.033
