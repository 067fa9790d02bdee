"""Sweeps: specs checked before anything runs, cells as rows, resumable after ``kill -9``.

The resume test runs a real 8-cell sweep on 2 Dask workers in a subprocess, kills its
whole process group with SIGKILL once some cells have landed, runs it again, and checks
that the dataset then holds every cell exactly once, equal (but for wall time) to the
rows of the same sweep run without interruption.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

from armswing.errors import ConfigError
from armswing.sweep.engine import CELLS_DIR, RESULTS_FILE, run_sweep
from armswing.sweep.spec import latin_hypercube, load_sweep_spec, sweep_spec_from_table
from short_jumps import SHORT_BASE

pytestmark = pytest.mark.xdist_group("sweep")

# 8 cells: ok (at rest within the time-out, on target), fell (an 80 N s backward push at the
# apex) and error (an unreachable height).
MIXED_SPEC = (
    '[sweep]\nname = "mixed"\n'
    + SHORT_BASE
    + """
[base.perturbation.push]
at = "apex"
duration_s = 0.05
[factors]
height_m = [0.08, 5.0]
"perturbation.push.impulse_n_s" = [0.0, 80.0]
"""
)


def _write(tmp_path: Path, text: str, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _rows(table) -> list[dict]:
    return table.drop_columns(["wall_s"]).to_pylist()


def test_a_killed_sweep_resumes_into_each_cell_exactly_once(tmp_path: Path) -> None:
    spec_path = _write(tmp_path, MIXED_SPEC)
    spec = load_sweep_spec(spec_path)
    assert len(spec.cells) == 8
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "armswing.cli", "sweep", str(spec_path), "--out", str(out)]
    proc = subprocess.Popen(
        [*command, "--workers", "2", "--quiet"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    cells = out / CELLS_DIR
    deadline = time.monotonic() + 180.0
    while time.monotonic() < deadline and proc.poll() is None:
        if cells.is_dir() and len(list(cells.glob("*.parquet"))) >= 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
    os.killpg(proc.pid, signal.SIGKILL)  # the client and its Dask workers, mid-sweep
    proc.wait(timeout=30)
    landed = len(list(cells.glob("*.parquet")))
    assert 2 <= landed < 8
    assert not (out / RESULTS_FILE).exists()

    resumed = run_sweep(spec, out, workers=2, quiet=True)
    assert resumed.ran == 8 - landed and resumed.reused == landed
    reference = run_sweep(spec, tmp_path / "uninterrupted", workers=0, quiet=True)
    assert reference.ran == 8

    dataset = ds.dataset(out / CELLS_DIR).to_table().sort_by("cell_index")
    ids = dataset.column("cell_id").to_pylist()
    assert sorted(ids) == sorted(c.cell_id for c in spec.cells)  # each cell exactly once
    expected = pq.read_table(tmp_path / "uninterrupted" / RESULTS_FILE)
    assert _rows(dataset) == _rows(expected)
    assert _rows(pq.read_table(out / RESULTS_FILE)) == _rows(expected)
    statuses = {
        (r["height_m"], r["perturbation.push.impulse_n_s"]): r["status"] for r in _rows(expected)
    }
    assert statuses[(0.08, 0.0)] == "ok"
    assert statuses[(0.08, 80.0)] == "fell"
    assert statuses[(5.0, 0.0)] == statuses[(5.0, 80.0)] == "error"
    message = next(r["message"] for r in _rows(expected) if r["status"] == "error")
    assert message.startswith("InfeasibleJumpError: jump height 5 m is out of reach")

    # Run again: nothing left to run. A changed spec is refused in the same directory.
    assert run_sweep(spec, out, workers=0, quiet=True).ran == 0
    changed = load_sweep_spec(_write(tmp_path, MIXED_SPEC.replace("0.08", "0.09"), "b.toml"))
    with pytest.raises(ConfigError, match=r"holds the sweep 'mixed' of another spec"):
        run_sweep(changed, out, workers=0, quiet=True)


def test_the_dataset_reads_in_pandas_polars_and_duckdb(tmp_path: Path) -> None:
    import duckdb
    import pandas as pd
    import polars as pl

    text = (
        '[sweep]\nname = "tiny"\nscenarios = ["AS"]\n'
        + SHORT_BASE
        + "[factors]\nheight_m = [5.0, 6.0]\n"
    )
    spec = sweep_spec_from_table(__import__("tomllib").loads(text))
    run_sweep(spec, tmp_path / "tiny", workers=0, quiet=True)
    cells = tmp_path / "tiny" / CELLS_DIR
    assert pd.read_parquet(cells).shape[0] == 2
    assert pl.read_parquet(str(cells / "*.parquet")).height == 2
    count = duckdb.sql(f"select count(*) from read_parquet('{cells}/*.parquet')").fetchall()
    assert count == [(2,)]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[factors]\nheigth_m = [0.1]\n", r"unknown factor 'factors.heigth_m'"),
        ("[factors]\nheight_m = []\n", r"'factors.height_m' is an empty list"),
        ("[factors]\nheight_m = 0.1\n", r"'factors.height_m' must be a list of values"),
        ("[factors]\nheight_m = [0.1, 'high']\n", r"'factors.height_m' mixes value types"),
        ("[factors]\nheight_m = [0.1, 0.1]\n", r"'factors.height_m' lists 0.1 twice"),
        ("[factors]\nheight_m = ['high']\n", r"field 'height_m' must be a finite number"),
        ("[factors]\ncontroller = ['ours']\n", r"controller must be one of"),
        (
            '[sweep]\ndesign = "lhs"\nsamples = 4\n[factors]\nheight_m = {min = 0.2, max = 0.1}\n',
            r"'factors.height_m' is an empty range: min 0.2 must be below max 0.1",
        ),
        ('[sweep]\ndesign = "lhs"\n[factors]\n', r"'sweep.samples' must be >= 1"),
        ("[sweep]\nseeds = [0, 1]\n", r"varies the noise seed, but the base config has no"),
        ("[sweep]\nscenarios = ['AS', 'XS']\n", r"'sweep.scenarios' must list some of"),
        ("[sweep]\nworkers = 2\n", r"unknown key 'sweep.workers'"),
        ("[base.jump]\nheight = 0.1\n", r"unknown field 'jump.height'"),
        ("[grid]\n", r"unknown table\(s\) \['grid'\]"),
    ],
)
def test_bad_specs_are_refused_by_key_before_anything_runs(
    tmp_path: Path, text: str, message: str
) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError, match=message) as info:
        load_sweep_spec(path)
    assert "\n" not in str(info.value)


def test_the_cli_refuses_a_bad_spec_in_one_line_and_writes_nothing(tmp_path: Path) -> None:
    path = _write(tmp_path, "[factors]\nheight_m = []\n")
    out = tmp_path / "never"
    done = subprocess.run(
        [sys.executable, "-m", "armswing.cli", "sweep", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0
    assert "'factors.height_m' is an empty list" in done.stderr
    assert not out.exists()


def test_a_grid_is_every_combination_and_lhs_one_sample_per_stratum() -> None:
    grid = sweep_spec_from_table(
        {
            "sweep": {"scenarios": ["AS", "NAS"]},
            "factors": {"height_m": [0.1, 0.15, 0.2], "controller": ["paper", "armswing"]},
        }
    )
    combos = {(c.factors["height_m"], c.factors["controller"], c.scenario) for c in grid.cells}
    assert len(grid.cells) == len(combos) == 12
    assert {c.config.height_m for c in grid.cells} == {0.1, 0.15, 0.2}
    unit = latin_hypercube(10, 3, seed=4)
    for j in range(3):  # one point in each tenth of every factor's range
        assert sorted((unit[:, j] * 10).astype(int)) == list(range(10))
    lhs = sweep_spec_from_table(
        {
            "sweep": {"design": "lhs", "samples": 5, "scenarios": ["AS"]},
            "factors": {"height_m": {"min": 0.1, "max": 0.2}},
        }
    )
    heights = sorted(c.config.height_m for c in lhs.cells)
    assert [int((h - 0.1) / 0.1 * 5) for h in heights] == [0, 1, 2, 3, 4]


def test_keep_runs_keeps_each_cells_run_directory(tmp_path: Path) -> None:
    text = (
        '[sweep]\nname = "keep"\nscenarios = ["NAS"]\n'
        + SHORT_BASE
        + "[factors]\nheight_m = [0.08]\n"
    )
    spec = sweep_spec_from_table(__import__("tomllib").loads(text))
    run_sweep(spec, tmp_path / "keep", workers=0, quiet=True, keep_runs=True)
    run_dir = tmp_path / "keep" / "runs" / spec.cells[0].cell_id
    assert (run_dir / "log.parquet").is_file() and (run_dir / "run.json").is_file()
    row = pq.read_table(tmp_path / "keep" / RESULTS_FILE).to_pylist()[0]
    meta = __import__("json").loads((run_dir / "run.json").read_text())
    assert row["status"] == "ok"
    assert row["reached_height_m"] == pytest.approx(meta["result"]["height_m"], abs=1e-12)


def test_series_count_and_targets_are_factors(tmp_path: Path) -> None:
    import tomllib

    spec = sweep_spec_from_table(
        tomllib.loads('[sweep]\nscenarios = ["NAS"]\n[factors]\njump_count = [1, 3]\n')
    )
    configs = {c.factors["jump_count"]: c.config for c in spec.cells}
    assert configs[3].targets() == ((0.15, 0.1),) * 3 and configs[3].is_series
    assert not configs[1].is_series
    targets = sweep_spec_from_table(
        tomllib.loads("[factors]\nseries_targets = [[[5.0, 0.1], [0.1, 0.1]], [[0.1, 0.1]]]\n")
    )
    assert {c.config.targets() for c in targets.cells} == {((5.0, 0.1), (0.1, 0.1)), ((0.1, 0.1),)}
    with pytest.raises(ConfigError, match=r"jump_count = 3 but 2 series targets"):
        sweep_spec_from_table(
            tomllib.loads(
                "[factors]\njump_count = [3]\nseries_targets = [[[0.1, 0.1], [0.1, 0.1]]]\n"
            )
        )
    # A list-valued factor is stored as JSON text; an unreachable first jump is an error row.
    only = sweep_spec_from_table(
        tomllib.loads(
            '[sweep]\nscenarios = ["NAS"]\n[factors]\nseries_targets = [[[5.0, 0.1], [0.1, 0.1]]]\n'
        )
    )
    run_sweep(only, tmp_path / "series", workers=0, quiet=True)
    (row,) = pq.read_table(tmp_path / "series" / RESULTS_FILE).to_pylist()
    assert row["series_targets"] == "[[5.0, 0.1], [0.1, 0.1]]"
    assert row["status"] == "error" and "out of reach" in row["message"]
