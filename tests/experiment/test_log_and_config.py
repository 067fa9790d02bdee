"""The run log round-trips through Parquet, writes atomically, and jump configs are checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from armswing.errors import ConfigError
from armswing.experiment.config import JumpConfig, jump_config_from_table, load_jump_config
from armswing.experiment.log import LogWriter, column_names, write_log_files
from armswing.outputs import atomic_directory

JOINTS = ("a", "b")


def filled_log(n: int = 5) -> LogWriter:
    log = LogWriter(JOINTS, capacity=10)
    for i in range(n):
        log.append(
            {
                "time_s": 0.001 * i,
                "phase": "stand" if i < 3 else "jumping",
                "com_z_m": 0.7 + i,
                "contact_left": i % 2 == 0,
                "qp_status": "ok",
                "fallback": False,
            },
            {"q": np.array([i, -i]), "qd": np.zeros(2), "tau_cmd": np.ones(2), "tau": np.ones(2)},
        )
    return log


def test_parquet_round_trip(tmp_path: Path) -> None:
    log = filled_log()
    write_log_files(tmp_path, log.to_table(), {"scenario": "AS", "x": np.float64(1.5)})
    table = pq.read_table(tmp_path / "log.parquet")
    assert table.column_names == column_names(JOINTS)
    assert table.num_rows == 5
    np.testing.assert_array_equal(table.column("q_b_rad").to_numpy(), [0, -1, -2, -3, -4])
    assert table.column("phase").to_pylist() == ["stand"] * 3 + ["jumping"] * 2
    assert table.column("contact_left").to_pylist() == [True, False, True, False, True]
    assert np.isnan(table.column("com_x_m").to_numpy()).all()  # never written: NaN, not 0
    assert '"x": 1.5' in (tmp_path / "run.json").read_text()


def test_same_log_same_bytes(tmp_path: Path) -> None:
    for name in ("one", "two"):
        (tmp_path / name).mkdir()
        write_log_files(tmp_path / name, filled_log().to_table(), {"k": 1})
    assert (tmp_path / "one" / "log.parquet").read_bytes() == (
        tmp_path / "two" / "log.parquet"
    ).read_bytes()


def test_capacity_is_enforced() -> None:
    log = filled_log(10)
    with pytest.raises(IndexError, match="capacity 10"):
        log.append({"time_s": 1.0}, {})


def test_atomic_directory_leaves_nothing_on_error(tmp_path: Path) -> None:
    final = tmp_path / "run"
    with pytest.raises(RuntimeError), atomic_directory(final) as tmp:
        (tmp / "log.parquet").write_text("half")
        raise RuntimeError("simulated failure")
    assert list(tmp_path.iterdir()) == []


def test_atomic_directory_replaces_whole(tmp_path: Path) -> None:
    final = tmp_path / "run"
    final.mkdir()
    (final / "stale.txt").write_text("old")
    with atomic_directory(final) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert sorted(p.name for p in final.iterdir()) == ["new.txt"]


def test_jump_config_checks() -> None:
    assert JumpConfig().substeps == 2
    with pytest.raises(ConfigError, match=r"scenario must be one of \('AS', 'NAS'\), got 'XS'"):
        JumpConfig(scenario="XS")
    with pytest.raises(ConfigError, match=r"jump height must be > 0 m, got -0\.1"):
        JumpConfig(height_m=-0.1)
    with pytest.raises(ConfigError, match="'height_m' must be a finite number, got nan"):
        JumpConfig(height_m=float("nan"))
    with pytest.raises(ConfigError, match="whole number of simulation steps"):
        JumpConfig(control_rate_hz=1000.0, sim_timestep_s=0.0003)
    with pytest.raises(ConfigError, match=r"x\.toml: unknown field 'jump\.hieght_m'"):
        jump_config_from_table({"hieght_m": 0.1}, "x.toml")
    with pytest.raises(ConfigError, match=r"field 'jump\.height_m' must be a number, got 'high'"):
        jump_config_from_table({"height_m": "high"}, "x.toml")


def test_load_jump_config(tmp_path: Path) -> None:
    path = tmp_path / "jump.toml"
    path.write_text("[jump]\nscenario = 'NAS'\nheight_m = 0.12\n")
    config = load_jump_config(path)
    assert (config.scenario, config.height_m, config.arm_swing) == ("NAS", 0.12, False)
    with pytest.raises(ConfigError, match="does not exist"):
        load_jump_config(tmp_path / "none.toml")


def test_the_readme_toml_example_is_a_valid_experiment(tmp_path: Path) -> None:
    import re

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    example = re.search(r"```toml\n(.*?)```", readme, re.S)
    assert example is not None
    path = tmp_path / "experiment.toml"
    path.write_text(example.group(1))
    config = load_jump_config(path)
    assert config.controller == "paper" and config.controller_switches == {
        "flight_torso_level": True
    }
    assert config.phase_wbc("landing").config.torso_level.weight == 50.0
    assert "torso_level" in config.phase_wbc("flight").tasks
