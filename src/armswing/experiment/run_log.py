"""A logged jump run on disk: ``log.parquet`` (one row per control tick) and ``run.json``.

This module is the contract between the jump run (``armswing.experiment``) and the
evaluation. A run directory holds

* ``log.parquet``: the columns listed by :func:`required_columns`, one row per
  control tick (1 kHz), float64 unless said otherwise. ``phase`` is a string, one of
  :data:`PHASES`; ``contact_left``/``contact_right`` and ``fallback`` are booleans;
  ``qp_status`` is a string (``"ok"`` or the name of a failure).
* ``run.json``: the run's metadata (scenario, joint names, mass, standing CoM height,
  plan, result), see :data:`REQUIRED_METADATA`.

:func:`load_run` reads and validates such a directory into a :class:`Run`;
:func:`write_run` writes one (used by the synthetic runs and by tests).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from armswing.errors import ArmswingError
from armswing.experiment import log as log_format
from armswing.experiment.config import SCENARIOS as CONFIG_SCENARIOS
from armswing.experiment.phases import LOG_PHASES

LOG_FILE = log_format.LOG_FILE
META_FILE = log_format.META_FILE

#: The phases of a jump run, in the order they occur (the phase machine's log labels).
PHASES: tuple[str, ...] = LOG_PHASES
#: The two scenarios of the paper (sec. V): with arm swing and without.
SCENARIOS: tuple[str, ...] = CONFIG_SCENARIOS
FEET: tuple[str, ...] = log_format.FEET

#: Columns that do not depend on the robot's joints.
BASE_COLUMNS: tuple[str, ...] = (
    "time_s",
    "phase",
    "com_x_m",
    "com_y_m",
    "com_z_m",
    "com_vx_m_per_s",
    "com_vy_m_per_s",
    "com_vz_m_per_s",
    "hg_pitch_n_m_s",
    "hg_pitch_rate_n_m",
    "hg_roll_n_m_s",
    "hg_yaw_n_m_s",
    "ref_com_x_m",
    "ref_com_z_m",
    "ref_com_vx_m_per_s",
    "ref_com_vz_m_per_s",
    "qp_status",
    "fallback",
)
STRING_COLUMNS: frozenset[str] = frozenset(log_format.STRING_COLUMNS)
BOOL_COLUMNS: frozenset[str] = frozenset(log_format.BOOL_COLUMNS)

#: Keys that ``run.json`` must have.
REQUIRED_METADATA: tuple[str, ...] = (
    "scenario",
    "joint_names",
    "arm_joints",
    "swing_joints",
    "mass_kg",
    "com_height_standing_m",
    "result",
)


class RunLogError(ArmswingError):
    """A run directory is missing, malformed or lacks a column the evaluation needs."""


def joint_columns(joint: str) -> tuple[str, str, str, str]:
    """The four log columns of one joint: angle, speed, commanded and applied torque."""
    return (f"q_{joint}_rad", f"qd_{joint}_rad_s", f"tau_cmd_{joint}_nm", f"tau_{joint}_nm")


def foot_columns(foot: str) -> tuple[str, ...]:
    """The log columns of one foot: GRF on the foot and sole position in world, contact."""
    return (
        f"grf_{foot}_x_n",
        f"grf_{foot}_y_n",
        f"grf_{foot}_z_n",
        f"foot_{foot}_x_m",
        f"foot_{foot}_y_m",
        f"foot_{foot}_z_m",
        f"contact_{foot}",
    )


def required_columns(joint_names: Sequence[str]) -> tuple[str, ...]:
    """Every column a log of a robot with these joints must have."""
    columns = list(BASE_COLUMNS)
    for joint in joint_names:
        columns.extend(joint_columns(joint))
    for foot in FEET:
        columns.extend(foot_columns(foot))
    return tuple(columns)


@dataclass(frozen=True)
class Run:
    """One logged jump run.

    Attributes:
        columns: Log column name -> (n,) array; float64 unless the column is a string
            (``phase``, ``qp_status``: object arrays of ``str``) or a boolean.
        metadata: The parsed ``run.json``.
        path: The run directory it was loaded from (``None`` for an in-memory run).
    """

    columns: Mapping[str, np.ndarray]
    metadata: Mapping[str, Any]
    path: Path | None = field(default=None, compare=False)

    @property
    def scenario(self) -> str:
        """``"AS"`` (arm swing) or ``"NAS"`` (no arm swing)."""
        return str(self.metadata["scenario"])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.metadata["joint_names"])

    @property
    def arm_joints(self) -> tuple[str, ...]:
        return tuple(self.metadata["arm_joints"])

    @property
    def swing_joints(self) -> tuple[str, ...]:
        return tuple(self.metadata["swing_joints"])

    @property
    def legs_trunk_joints(self) -> tuple[str, ...]:
        """Every joint that is not an arm joint: the paper's lower extremities (sec. V-C)."""
        arms = set(self.arm_joints)
        return tuple(j for j in self.joint_names if j not in arms)

    @property
    def mass_kg(self) -> float:
        return float(self.metadata["mass_kg"])

    @property
    def com_height_standing_m(self) -> float:
        return float(self.metadata["com_height_standing_m"])

    @property
    def result(self) -> Mapping[str, Any]:
        return dict(self.metadata.get("result") or {})

    @property
    def time_s(self) -> np.ndarray:
        return self.columns["time_s"]

    @property
    def phase(self) -> np.ndarray:
        return self.columns["phase"]

    def column(self, name: str) -> np.ndarray:
        """One column by name; :class:`RunLogError` naming the run if it is absent."""
        try:
            return self.columns[name]
        except KeyError:
            where = self.path if self.path is not None else "in-memory run"
            raise RunLogError(
                f"{where}: the log has no column '{name}'; the jump run must log it "
                "(see armswing.experiment.run_log.required_columns)"
            ) from None

    def joint_matrix(self, prefix: str, suffix: str, joints: Sequence[str]) -> np.ndarray:
        """Columns ``{prefix}{joint}{suffix}`` stacked as (n, len(joints))."""
        n = len(self.time_s)
        if not joints:
            return np.zeros((n, 0))
        return np.stack([self.column(f"{prefix}{j}{suffix}") for j in joints], axis=1)


def validate_run(run: Run, where: str) -> None:
    """Check that a run has everything the evaluation reads; :class:`RunLogError` if not."""
    meta = run.metadata
    for key in REQUIRED_METADATA:
        if key not in meta:
            raise RunLogError(f"{where}: {META_FILE} has no key '{key}'")
    if meta["scenario"] not in SCENARIOS:
        raise RunLogError(
            f"{where}: {META_FILE} scenario is {meta['scenario']!r}; expected one of {SCENARIOS}"
        )
    for key in ("joint_names", "arm_joints", "swing_joints"):
        value = meta[key]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise RunLogError(f"{where}: {META_FILE} '{key}' must be a list of joint names")
    unknown = sorted(set(meta["arm_joints"]) - set(meta["joint_names"]))
    if unknown:
        raise RunLogError(f"{where}: arm_joints {unknown} are not in joint_names")
    for key in ("mass_kg", "com_height_standing_m"):
        value = meta[key]
        if not isinstance(value, int | float) or not math.isfinite(value):
            raise RunLogError(
                f"{where}: {META_FILE} '{key}' must be a finite number, got {value!r}"
            )
    if float(meta["mass_kg"]) <= 0.0:
        raise RunLogError(f"{where}: {META_FILE} 'mass_kg' must be positive, got {meta['mass_kg']}")
    if not isinstance(meta["result"], dict):
        raise RunLogError(f"{where}: {META_FILE} 'result' must be an object")
    missing = [c for c in required_columns(meta["joint_names"]) if c not in run.columns]
    if missing:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise RunLogError(f"{where}: {LOG_FILE} lacks {len(missing)} column(s): {shown}")
    time = run.columns["time_s"]
    if len(time) < 2:
        raise RunLogError(f"{where}: {LOG_FILE} has {len(time)} row(s); a run needs at least 2")
    if not np.all(np.isfinite(time)) or not np.all(np.diff(time) > 0.0):
        raise RunLogError(f"{where}: {LOG_FILE} 'time_s' must be finite and strictly increasing")
    bad = sorted({str(p) for p in run.columns["phase"]} - set(PHASES))
    if bad:
        raise RunLogError(
            f"{where}: {LOG_FILE} 'phase' has unknown value(s) {bad}; expected {PHASES}"
        )


def _table_to_columns(table: pa.Table) -> dict[str, np.ndarray]:
    columns: dict[str, np.ndarray] = {}
    for name in table.column_names:
        chunked = table.column(name)
        if name in STRING_COLUMNS:
            columns[name] = np.asarray(chunked.to_pylist(), dtype=object)
        elif name in BOOL_COLUMNS:
            columns[name] = np.asarray(chunked.to_numpy(zero_copy_only=False), dtype=bool)
        else:
            columns[name] = np.asarray(chunked.to_numpy(zero_copy_only=False), dtype=np.float64)
    return columns


def add_run_dir_argument(parser: argparse.ArgumentParser) -> None:
    """The ``DIR`` argument of the commands that read a logged run (replay, render)."""
    parser.add_argument("run_dir", metavar="DIR", help="run directory written by 'armswing jump'")


def load_run(run_dir: str | Path) -> Run:
    """Read and validate a run directory (``log.parquet`` + ``run.json``).

    Args:
        run_dir: The directory the jump run wrote.

    Returns:
        The run, its columns as numpy arrays.

    Raises:
        RunLogError: The directory or a file is missing or unreadable, ``run.json`` lacks a
            key, or the log lacks a column or has a malformed one.
    """
    path = Path(run_dir)
    if not path.is_dir():
        raise RunLogError(f"{path}: no such run directory; run 'armswing jump' to make one")
    meta_path = path / META_FILE
    log_path = path / LOG_FILE
    for file in (meta_path, log_path):
        if not file.is_file():
            raise RunLogError(
                f"{path}: missing {file.name}; a run directory holds {LOG_FILE} and {META_FILE}"
            )
    try:
        metadata = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as e:
        raise RunLogError(f"{meta_path}: not valid JSON ({e})") from None
    if not isinstance(metadata, dict):
        raise RunLogError(f"{meta_path}: must hold a JSON object, got {type(metadata).__name__}")
    try:
        table = pq.read_table(log_path)
    except (OSError, pa.ArrowException) as e:
        raise RunLogError(f"{log_path}: not a readable Parquet file ({e})") from None
    try:
        columns = _table_to_columns(table)
    except (pa.ArrowException, TypeError, ValueError) as e:
        raise RunLogError(f"{log_path}: a column has the wrong type ({e})") from None
    run = Run(columns=columns, metadata=metadata, path=path)
    validate_run(run, str(path))
    return run


def write_run(run: Run, run_dir: str | Path) -> Path:
    """Write a run as ``log.parquet`` + ``run.json`` into ``run_dir`` (created if needed)."""
    path = Path(run_dir)
    path.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for name, values in run.columns.items():
        if name in STRING_COLUMNS:
            arrays[name] = pa.array([str(v) for v in values], type=pa.string())
        elif name in BOOL_COLUMNS:
            arrays[name] = pa.array(np.asarray(values, dtype=bool))
        else:
            arrays[name] = pa.array(np.asarray(values, dtype=np.float64))
    log_format.write_log_files(path, pa.table(arrays), dict(run.metadata))
    return path
