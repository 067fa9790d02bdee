"""A full jump run, AS and NAS, checked from its saved log: determinism, replay and physics.

One run per scenario is shared by the module (``outcome``, ``run_log``). The physics checks
read only the files a run writes (``log.parquet`` + ``run.json``), so they hold for any run
directory; they do not fix the jump's numbers, which change while the control is tuned.
The height and distance tolerances of the issue are not checked here.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pytest

from armswing.cli.replay import configurations_from_log, qpos_frames_from_log
from armswing.errors import ConfigError
from armswing.experiment.config import JumpConfig
from armswing.experiment.run import (
    FELL_COM_FRACTION,
    FELL_TILT_RAD,
    JumpOutcome,
)
from armswing.experiment.run_log import Run, load_run
from armswing.experiment.runner import run_jump, save_outcome
from armswing.robot.actuator import ActuatorModel
from armswing.robot.mujoco_model import build_mujoco_model
from armswing.robot.robot import Robot, load_robot
from default_jumps import DEFAULT_JUMPS_GROUP, default_jump

TORQUE_TOLERANCE_NM = 1e-9
MAX_FOOT_SLIP_M = 0.01  # horizontal sole travel allowed during one stance
REPLAY_TOLERANCE = 1e-12
PHASE_ORDER = ("stand", "crouch", "jumping", "flight", "landing")


pytestmark = pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)


@pytest.fixture(scope="module", params=("AS", "NAS"))
def outcome(request: pytest.FixtureRequest) -> JumpOutcome:
    return default_jump("armswing", request.param)


@pytest.fixture(scope="module")
def run_dir(outcome: JumpOutcome, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return save_outcome(outcome, tmp_path_factory.mktemp("run") / outcome.metadata["scenario"])


@pytest.fixture(scope="module")
def run_log(run_dir: Path) -> Run:
    return load_run(run_dir)


@pytest.fixture(scope="module")
def robot(run_log: Run) -> Robot:
    return load_robot(run_log.metadata["config"]["robot"])


def joint_matrix(run: Run, kind: str, unit: str) -> np.ndarray:
    """(n, nu) of the per-joint columns ``{kind}_{joint}_{unit}``, robot joint order."""
    return np.column_stack([run.columns[f"{kind}_{j}_{unit}"] for j in run.metadata["joint_names"]])


def contiguous_runs(mask: np.ndarray) -> list[slice]:
    """The maximal runs of consecutive True in ``mask``, as slices."""
    edges = np.diff(np.concatenate(([0], mask.astype(int), [0])))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [slice(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def nan_as_null(table: pa.Table) -> pa.Table:
    """``table`` with NaN floats as nulls: ``Table.equals`` holds NaN != NaN, nulls equal."""
    columns = [
        pc.if_else(pc.is_nan(col), pa.scalar(None, col.type), col)
        if pa.types.is_floating(col.type)
        else col
        for col in table.columns
    ]
    return pa.Table.from_arrays(columns, names=table.column_names)


# ------------------------------------------------------------------ helpers are right
def test_contiguous_runs() -> None:
    mask = np.array([True, True, False, True, False, False, True])
    assert contiguous_runs(mask) == [slice(0, 2), slice(3, 4), slice(6, 7)]
    assert contiguous_runs(np.zeros(3, dtype=bool)) == []


def test_nan_as_null_compares_nan_positions() -> None:
    a = pa.table({"x": pa.array([1.0, np.nan, 3.0]), "s": ["a", "b", "c"]})
    assert not a.equals(a)  # why the helper exists
    assert nan_as_null(a).equals(nan_as_null(a))
    b = pa.table({"x": pa.array([1.0, 2.0, np.nan]), "s": ["a", "b", "c"]})
    assert not nan_as_null(a).equals(nan_as_null(b))


# ------------------------------------------------------------------------ determinism
def test_same_config_gives_identical_log_and_run_json(
    outcome: JumpOutcome, run_dir: Path, tmp_path: Path
) -> None:
    config = JumpConfig.from_dict(outcome.metadata["config"])
    again = run_jump(config)  # a fresh run, without the residual checks of the cached one
    assert again.log.n == outcome.log.n
    assert nan_as_null(again.log.to_table()).equals(nan_as_null(outcome.log.to_table()))
    np.testing.assert_array_equal(again.qpos_frames, outcome.qpos_frames)
    second = save_outcome(again, tmp_path / "again")
    for name in ("log.parquet", "run.json"):
        assert (second / name).read_bytes() == (run_dir / name).read_bytes(), name


def test_run_json_is_reproducible_and_timing_is_apart(run_dir: Path, run_log: Run) -> None:
    result = run_log.metadata["result"]
    assert "wall_s" not in result and "real_time_factor" not in result
    assert "wall_s" not in json.dumps(run_log.metadata)  # no wall-clock time at any depth
    timing = load_timing(run_dir)
    assert timing["wall_s"] > 0.0
    assert timing["real_time_factor"] == pytest.approx(
        result["simulated_s"] / timing["wall_s"], rel=1e-12
    )


def load_timing(run_dir: Path) -> dict[str, float]:
    return dict(json.loads((run_dir / "timing.json").read_text()))


# ----------------------------------------------------------------------------- replay
def test_log_to_qpos_reproduces_the_simulated_frames(
    outcome: JumpOutcome, run_log: Run, robot: Robot
) -> None:
    model, imap = build_mujoco_model(robot)
    frames = qpos_frames_from_log(run_log.columns, robot.joint_names, imap, model.nq, model.nv)
    assert frames.shape == outcome.qpos_frames.shape
    np.testing.assert_allclose(frames, outcome.qpos_frames, rtol=0.0, atol=REPLAY_TOLERANCE)


def test_log_configuration_order_and_missing_column(run_log: Run, robot: Robot) -> None:
    q = configurations_from_log(run_log.columns, robot.joint_names)
    assert q.shape == (len(run_log.columns["time_s"]), robot.model.nq)
    np.testing.assert_array_equal(q[:, 6], run_log.columns["base_qw"])
    last = robot.joint_names[-1]
    np.testing.assert_array_equal(q[:, -1], run_log.columns[f"q_{last}_rad"])
    columns = dict(run_log.columns)
    del columns["base_qw"]
    with pytest.raises(ConfigError, match=r"lacks the configuration column\(s\) \['base_qw'\]"):
        configurations_from_log(columns, robot.joint_names)


# ---------------------------------------------------------------------------- physics
def test_phases_in_order_and_switch_times_match_the_log(run_log: Run) -> None:
    phase = run_log.columns["phase"]
    time_s = run_log.columns["time_s"]
    blocks = [str(phase[0])] + [
        str(p) for p, q in zip(phase[1:], phase[:-1], strict=True) if p != q
    ]
    assert tuple(blocks) == PHASE_ORDER
    switches = run_log.metadata["result"]["phase_switch_times_s"]
    first_s = {name: time_s[np.flatnonzero(phase == name)[0]] for name in PHASE_ORDER}
    for previous, name in itertools.pairwise(PHASE_ORDER):
        # A switch time lies after the previous phase began and no later than the first
        # tick of its phase (a debounced switch is dated back to the event that caused it).
        assert first_s[previous] < switches[name] <= first_s[name] + 1e-9, name
    assert switches["landing"] < switches["rest"] <= time_s[-1]


def test_applied_torques_within_the_actuator_limits(run_log: Run, robot: Robot) -> None:
    """Row i's applied torque is row i's command through the actuator model at row i's speed
    (docs/log-format.md), within the torque-speed bounds at that speed."""
    actuators = ActuatorModel(robot.limits)
    qd = joint_matrix(run_log, "qd", "rad_s")
    tau = joint_matrix(run_log, "tau", "nm")
    tau_cmd = joint_matrix(run_log, "tau_cmd", "nm")
    assert np.all(np.isfinite(tau)) and np.abs(tau).max() > 0.0
    lower, upper = actuators.torque_bounds_nm(qd)
    assert np.all(tau <= upper + TORQUE_TOLERANCE_NM)
    assert np.all(tau >= lower - TORQUE_TOLERANCE_NM)
    np.testing.assert_allclose(
        tau, actuators.apply(tau_cmd, qd), rtol=0.0, atol=TORQUE_TOLERANCE_NM
    )


def test_does_not_fall(run_log: Run) -> None:
    meta = run_log.metadata
    assert meta["result"]["fell"] is False
    ground_m = meta["config"]["ground_height_m"]
    com_above_ground_m = run_log.columns["com_z_m"] - ground_m
    assert com_above_ground_m.min() > FELL_COM_FRACTION * meta["com_height_standing_m"]
    assert np.abs(run_log.columns["torso_pitch_rad"]).max() < FELL_TILT_RAD


def test_lands_on_both_feet_and_ends_standing_on_both(run_log: Run) -> None:
    both = run_log.columns["contact_left"] & run_log.columns["contact_right"]
    landing = run_log.columns["phase"] == "landing"
    assert landing.any()
    assert both[landing].any()
    assert both[-1]
    flight = run_log.columns["phase"] == "flight"
    assert not (run_log.columns["contact_left"][flight].all())  # it did leave the ground


def test_no_horizontal_foot_slip_during_stance(run_log: Run) -> None:
    """Each stance (consecutive ticks with both feet in contact) of the jumping and of the
    landing phase: each sole stays within 1 cm (horizontally) of where the stance began.

    A bounce, with both feet off the ground, ends a stance; where the feet come down again
    is not slip.
    """
    phase = run_log.columns["phase"]
    both = run_log.columns["contact_left"] & run_log.columns["contact_right"]
    for name in ("jumping", "landing"):
        stances = contiguous_runs(both & (phase == name))
        assert stances, f"no double-support stance in the {name} phase"
        for stance in stances:
            for foot in ("left", "right"):
                xy = np.column_stack(
                    [run_log.columns[f"foot_{foot}_x_m"], run_log.columns[f"foot_{foot}_y_m"]]
                )[stance]
                slip_m = np.linalg.norm(xy - xy[0], axis=1).max()
                assert slip_m < MAX_FOOT_SLIP_M, (name, foot, stance, slip_m)


def test_ends_at_rest(run_log: Run) -> None:
    """The run ended by the rest criterion, and the log shows rest over its last dwell."""
    meta = run_log.metadata
    result, config = meta["result"], meta["config"]
    assert result["end"] == "rest"
    assert result["time_to_rest_s"] is not None and result["time_to_rest_s"] > 0.0
    switches = result["phase_switch_times_s"]
    assert result["time_to_rest_s"] == pytest.approx(switches["rest"] - switches["landing"])
    time_s = run_log.columns["time_s"]
    resting = time_s >= switches["rest"] - 1e-9
    assert time_s[-1] - switches["rest"] >= config["rest_dwell_s"] - 1e-9
    speed = config["rest_speed_m_per_s"]
    assert np.abs(run_log.columns["com_vx_m_per_s"][resting]).max() < speed
    assert np.abs(run_log.columns["com_vz_m_per_s"][resting]).max() < speed
    momentum = config["rest_momentum_n_m_s"]
    assert np.abs(run_log.columns["hg_pitch_n_m_s"][resting]).max() < momentum
