"""The run log: one row per control tick, named columns, saved as Parquet + a JSON sidecar.

Columns (float64 unless noted; units in the names; see also ``docs/log-format.md``):

- ``time_s``, ``phase`` (string: stand, crouch, jumping, flight, landing)
- ``com_{x,y,z}_m``, ``com_v{x,y,z}_m_per_s``: whole-body CoM in world
- ``hg_pitch_n_m_s``, ``hg_pitch_rate_n_m``: pitch centroidal angular momentum and its rate
- ``hg_roll_n_m_s``, ``hg_yaw_n_m_s``: roll (about x) and yaw (about z) centroidal angular
  momentum (the rest is every component at rest)
- per joint J: ``q_J_rad``, ``qd_J_rad_s``, ``tau_cmd_J_nm``, ``tau_J_nm`` (applied)
- per foot F in (left, right): ``grf_F_{x,y,z}_n`` (ground force on the foot, world),
  ``foot_F_{x,y,z}_m`` (sole frame origin), ``contact_F`` (bool)
- base: ``base_{x,y,z}_m``, ``base_q{x,y,z,w}``, ``torso_pitch_rad``
- references: ``ref_com_{x,z}_m``, ``ref_com_v{x,z}_m_per_s``, ``ref_hg_pitch_n_m_s``,
  ``ref_flywheel_rad``
- solver: ``qp_status`` (string: ok or the fallback taken), ``fallback`` (bool)

Wall-clock quantities are kept out of the log, so that the same config gives the same log.

The writer preallocates every column (the float and bool ones as one contiguous row each of
a matrix), so logging a tick is one copy of a :class:`LogRow` into a column of it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

LOG_FILE = "log.parquet"
META_FILE = "run.json"
FEET = ("left", "right")
STRING_COLUMNS = ("phase", "qp_status")
BOOL_COLUMNS = ("contact_left", "contact_right", "fallback")


def column_names(joint_names: Sequence[str]) -> list[str]:
    """All float, bool and string columns of a run log, in their stored order."""
    cols = ["time_s", "phase"]
    cols += [f"com_{a}_m" for a in "xyz"] + [f"com_v{a}_m_per_s" for a in "xyz"]
    cols += ["hg_pitch_n_m_s", "hg_pitch_rate_n_m", "hg_roll_n_m_s", "hg_yaw_n_m_s"]
    cols += [f"base_{a}_m" for a in "xyz"] + [f"base_q{a}" for a in "xyzw"] + ["torso_pitch_rad"]
    for j in joint_names:
        cols += [f"q_{j}_rad", f"qd_{j}_rad_s", f"tau_cmd_{j}_nm", f"tau_{j}_nm"]
        cols += [f"qdd_cmd_{j}_rad_s2"]
    for f in FEET:
        cols += [f"grf_{f}_{a}_n" for a in "xyz"] + [f"foot_{f}_{a}_m" for a in "xyz"]
        cols += [f"contact_{f}"]
    cols += ["ref_com_x_m", "ref_com_z_m", "ref_com_vx_m_per_s", "ref_com_vz_m_per_s"]
    cols += ["ref_hg_pitch_n_m_s", "ref_flywheel_rad"]
    cols += ["qp_status", "fallback"]
    return cols


def numeric_column_names(joint_names: Sequence[str]) -> list[str]:
    """The float and bool columns of a run log (all but the strings), in their stored order:
    the order of :attr:`LogRow.values`."""
    return [c for c in column_names(joint_names) if c not in STRING_COLUMNS]


JOINT_KINDS = (
    ("q", "rad"),
    ("qd", "rad_s"),
    ("tau_cmd", "nm"),
    ("tau", "nm"),
    ("qdd_cmd", "rad_s2"),
)
"""Each per-joint column's kind and unit: ``{kind}_{joint}_{unit}``, in their stored order."""


class LogRow:
    """One tick's float and bool values in the order of :func:`numeric_column_names`, with a
    view of ``values`` for each block of adjacent columns that a tick fills together.

    Attributes:
        values: The whole row (bools as 0.0 / 1.0).
        time_s, hg_pitch_n_m_s, hg_pitch_rate_n_m, hg_roll_n_m_s, hg_yaw_n_m_s, fallback:
            Index of each in ``values``.
        com: (6,) ``com_{x,y,z}_m``, ``com_v{x,y,z}_m_per_s``.
        base: (8,) ``base_{x,y,z}_m``, ``base_q{x,y,z,w}``, ``torso_pitch_rad``.
        joints: (nu, 5) per joint ``q, qd, tau_cmd, tau, qdd_cmd`` (:data:`JOINT_KINDS`).
        feet: (2, 7) per foot (left, right) ``grf_{x,y,z}_n``, ``foot_{x,y,z}_m``, ``contact``.
        refs: (6,) ``ref_com_x_m``, ``ref_com_z_m``, ``ref_com_vx_m_per_s``,
            ``ref_com_vz_m_per_s``, ``ref_hg_pitch_n_m_s``, ``ref_flywheel_rad``.
    """

    def __init__(self, joint_names: Sequence[str]) -> None:
        self._names = numeric_column_names(joint_names)
        self._index = {c: k for k, c in enumerate(self._names)}
        self.values = np.full(len(self._names), np.nan)
        nu = len(joint_names)
        kind, unit = JOINT_KINDS[0]
        self._first_joint_column = f"{kind}_{joint_names[0]}_{unit}" if nu else "ref_com_x_m"
        self.time_s = self._index["time_s"]
        self.hg_pitch_n_m_s = self._index["hg_pitch_n_m_s"]
        self.hg_pitch_rate_n_m = self._index["hg_pitch_rate_n_m"]
        self.hg_roll_n_m_s = self._index["hg_roll_n_m_s"]
        self.hg_yaw_n_m_s = self._index["hg_yaw_n_m_s"]
        self.fallback = self._index["fallback"]
        self.com = self._block([f"com_{a}_m" for a in "xyz"] + [f"com_v{a}_m_per_s" for a in "xyz"])
        self.base = self._block(
            [f"base_{a}_m" for a in "xyz"] + [f"base_q{a}" for a in "xyzw"] + ["torso_pitch_rad"]
        )
        self.joints = self._block(
            [f"{kind}_{j}_{unit}" for j in joint_names for kind, unit in JOINT_KINDS]
        ).reshape(nu, len(JOINT_KINDS))
        self.feet = self._block(
            [
                c
                for f in FEET
                for c in [f"grf_{f}_{a}_n" for a in "xyz"]
                + [f"foot_{f}_{a}_m" for a in "xyz"]
                + [f"contact_{f}"]
            ]
        ).reshape(len(FEET), 7)
        self.refs = self._block(
            [
                "ref_com_x_m",
                "ref_com_z_m",
                "ref_com_vx_m_per_s",
                "ref_com_vz_m_per_s",
                "ref_hg_pitch_n_m_s",
                "ref_flywheel_rad",
            ]
        )

    @property
    def layout(self) -> np.ndarray:
        """(11,) the index in :attr:`values` of ``time_s``, of the first of :attr:`com`,
        ``hg_pitch_n_m_s``, ``hg_pitch_rate_n_m``, ``hg_roll_n_m_s``, ``hg_yaw_n_m_s``, the
        first of :attr:`base`, :attr:`joints`, :attr:`feet` and :attr:`refs`, and
        ``fallback``: the blocks a compiled writer fills."""
        first = self._index
        return np.array(
            [
                self.time_s,
                first["com_x_m"],
                self.hg_pitch_n_m_s,
                self.hg_pitch_rate_n_m,
                self.hg_roll_n_m_s,
                self.hg_yaw_n_m_s,
                first["base_x_m"],
                first[self._first_joint_column],
                first["grf_left_x_n"],
                first["ref_com_x_m"],
                self.fallback,
            ],
            dtype=np.int64,
        )

    def _block(self, names: list[str]) -> np.ndarray:
        """The view of ``values`` over ``names``, which must be adjacent and in this order."""
        start = self._index[names[0]]
        if self._names[start : start + len(names)] != names:
            raise ValueError(f"log columns {names} are not adjacent in the stored order")
        return self.values[start : start + len(names)]


class LogWriter:
    """Preallocated per-tick log.

    A tick is stored either as a :class:`LogRow` (:meth:`append_row`, one copy: the closed
    loop's way) or as values by column name (:meth:`append`).
    """

    def __init__(self, joint_names: Sequence[str], capacity: int) -> None:
        self.joint_names = tuple(joint_names)
        self.columns = column_names(self.joint_names)
        self.capacity = capacity
        self.n = 0
        numeric = numeric_column_names(self.joint_names)
        self._index = {c: k for k, c in enumerate(numeric)}
        # (n_numeric, capacity): each column one contiguous row; NaN until written, bools False.
        self._numeric = np.full((len(numeric), capacity), np.nan)
        for c in BOOL_COLUMNS:
            self._numeric[self._index[c]] = 0.0
        self._other: dict[str, list[Any]] = {c: [""] * capacity for c in STRING_COLUMNS}
        self._joint_rows = {
            kind: [self._index[f"{kind}_{j}_{unit}"] for j in self.joint_names]
            for kind, unit in JOINT_KINDS
        }
        self._derived: dict[str, np.ndarray] = {}
        self.row = LogRow(self.joint_names)
        """A row of this log's columns to fill and pass to :meth:`append_row`, tick after tick
        (each tick must write every value it logs: the row keeps the last tick's)."""
        self.row_layout = self.row.layout
        """(11,) where a tick's values go in a column of :attr:`numeric_columns` (see
        :attr:`LogRow.layout`)."""

    def next_index(self) -> int:
        """The column the next tick is stored in (:attr:`numeric_columns`)."""
        if self.n >= self.capacity:
            raise IndexError(f"log capacity {self.capacity} exceeded")
        return self.n

    @property
    def numeric_columns(self) -> np.ndarray:
        """(n_numeric, capacity) the float and bool columns (bools as 0.0 / 1.0), in the
        order of :func:`numeric_column_names`: a tick written straight into column
        :meth:`next_index` is stored by :meth:`append_strings`."""
        return self._numeric

    def append_row(self, row: LogRow, phase: str, qp_status: str) -> None:
        """Store one tick: every float and bool column from ``row``, and the two strings."""
        i = self.next_index()
        self._numeric[:, i] = row.values
        self.append_strings(phase, qp_status)

    def append_strings(self, phase: str, qp_status: str) -> None:
        """Store the strings of the tick whose numbers are in column :meth:`next_index`
        of :attr:`numeric_columns`, which completes it."""
        i = self.next_index()
        self._other["phase"][i] = phase
        self._other["qp_status"][i] = qp_status
        self.n += 1

    def append(self, values: dict[str, Any], joints: dict[str, np.ndarray]) -> None:
        """Store one tick: scalar ``values`` by column name and (nu,) joint vectors by kind
        (columns not given stay NaN, bools False)."""
        i = self.next_index()
        for key, value in values.items():
            if key in self._other:
                self._other[key][i] = value
            else:
                self._numeric[self._index[key], i] = value
        for kind, vector in joints.items():
            rows = self._joint_rows[kind]
            if len(rows) != len(vector):
                raise ValueError(f"'{kind}' has {len(vector)} values for {len(rows)} joints")
            self._numeric[rows, i] = vector
        self.n += 1

    def relabel(self, name: str, start: int, stop: int, value: str) -> None:
        """Set a string column to ``value`` in rows ``start:stop`` (e.g. a phase decided late)."""
        if name not in self._other:
            raise KeyError(f"'{name}' is not a string column of the log")
        for i in range(max(start, 0), min(stop, self.n)):
            self._other[name][i] = value

    def add_column(self, name: str, values: np.ndarray) -> None:
        """Add a column computed after the run (e.g. a series' ``jump_index``), one value
        per filled row; it is stored after the others, with its own dtype."""
        values = np.asarray(values)
        if values.shape != (self.n,):
            raise ValueError(f"column '{name}' needs {self.n} values, got shape {values.shape}")
        if name in self.columns or name in self._derived:
            raise ValueError(f"the log already has a column '{name}'")
        self._derived[name] = values

    def column(self, name: str) -> np.ndarray:
        """A filled column (the first ``n`` rows; bool columns as bool)."""
        if name in self._derived:
            return self._derived[name]
        if name in self._other:
            return np.array(self._other[name][: self.n])
        values = self._numeric[self._index[name], : self.n]
        return values.astype(bool) if name in BOOL_COLUMNS else values

    def to_table(self) -> pa.Table:
        arrays = []
        for c in self.columns:
            if c in self._other:
                arrays.append(pa.array(self._other[c][: self.n], type=pa.string()))
            elif c in BOOL_COLUMNS:
                arrays.append(pa.array(self.column(c), type=pa.bool_()))
            else:
                arrays.append(pa.array(self.column(c), type=pa.float64()))
        names = list(self.columns)
        for name, values in self._derived.items():
            arrays.append(pa.array(values))
            names.append(name)
        return pa.Table.from_arrays(arrays, names=names)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def dumps_json(obj: Any) -> str:
    """Deterministic JSON (sorted keys, 2-space indent, numpy and paths converted)."""
    return json.dumps(obj, indent=2, sort_keys=True, default=_json_default, allow_nan=True) + "\n"


def write_log_files(directory: Path, table: pa.Table, metadata: dict[str, Any]) -> None:
    """Write ``log.parquet`` and ``run.json`` into ``directory`` (which must exist): the one
    place a run directory's files are written (a closed loop's through
    :func:`armswing.experiment.run_files.save_outcome`, a :class:`~armswing.experiment.run_log.Run`
    through :func:`armswing.experiment.run_log.write_run`)."""
    pq.write_table(table, directory / LOG_FILE, compression="zstd")
    (directory / META_FILE).write_text(dumps_json(metadata))
