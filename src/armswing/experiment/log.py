"""The run log: one row per control tick, named columns, saved as Parquet + a JSON sidecar.

Columns (float64 unless noted; units in the names; see also ``docs/log-format.md``):

- ``time_s``, ``phase`` (string: stand, crouch, jumping, flight, landing)
- ``com_{x,y,z}_m``, ``com_v{x,y,z}_m_per_s``: whole-body CoM in world
- ``hg_pitch_n_m_s``, ``hg_pitch_rate_n_m``: pitch centroidal angular momentum and its rate
- per joint J: ``q_J_rad``, ``qd_J_rad_s``, ``tau_cmd_J_nm``, ``tau_J_nm`` (applied)
- per foot F in (left, right): ``grf_F_{x,y,z}_n`` (ground force on the foot, world),
  ``foot_F_{x,y,z}_m`` (sole frame origin), ``contact_F`` (bool)
- base: ``base_{x,y,z}_m``, ``base_q{x,y,z,w}``, ``torso_pitch_rad``
- references: ``ref_com_{x,z}_m``, ``ref_com_v{x,z}_m_per_s``, ``ref_hg_pitch_n_m_s``,
  ``ref_flywheel_rad``
- solver: ``qp_status`` (string: ok or the fallback taken), ``fallback`` (bool)

Wall-clock quantities are kept out of the log, so that the same config gives the same log.

The writer preallocates every column, so logging costs one row copy per tick.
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
    cols += ["hg_pitch_n_m_s", "hg_pitch_rate_n_m"]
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


class LogWriter:
    """Preallocated per-tick log. ``row()`` gives a dict-like view of the current row."""

    def __init__(self, joint_names: Sequence[str], capacity: int) -> None:
        self.joint_names = tuple(joint_names)
        self.columns = column_names(self.joint_names)
        self.capacity = capacity
        self.n = 0
        self._float: dict[str, np.ndarray] = {}
        self._other: dict[str, list[Any]] = {}
        for c in self.columns:
            if c in STRING_COLUMNS:
                self._other[c] = [""] * capacity
            elif c in BOOL_COLUMNS:
                self._float[c] = np.zeros(capacity, dtype=bool)
            else:
                self._float[c] = np.full(capacity, np.nan)
        self._joint_cols = {
            kind: [f"{kind}_{j}_{unit}" for j in self.joint_names]
            for kind, unit in (
                ("q", "rad"),
                ("qd", "rad_s"),
                ("tau_cmd", "nm"),
                ("tau", "nm"),
                ("qdd_cmd", "rad_s2"),
            )
        }

    def append(self, values: dict[str, Any], joints: dict[str, np.ndarray]) -> None:
        """Store one tick: scalar ``values`` by column name and (nu,) joint vectors by kind."""
        if self.n >= self.capacity:
            raise IndexError(f"log capacity {self.capacity} exceeded")
        i = self.n
        for key, value in values.items():
            if key in self._other:
                self._other[key][i] = value
            else:
                self._float[key][i] = value
        for kind, vector in joints.items():
            for col, x in zip(self._joint_cols[kind], vector, strict=True):
                self._float[col][i] = x
        self.n += 1

    def relabel(self, name: str, start: int, stop: int, value: str) -> None:
        """Set a string column to ``value`` in rows ``start:stop`` (e.g. a phase decided late)."""
        if name not in self._other:
            raise KeyError(f"'{name}' is not a string column of the log")
        for i in range(max(start, 0), min(stop, self.n)):
            self._other[name][i] = value

    def column(self, name: str) -> np.ndarray:
        """A filled column (the first ``n`` rows)."""
        if name in self._other:
            return np.array(self._other[name][: self.n])
        return self._float[name][: self.n]

    def to_table(self) -> pa.Table:
        arrays = []
        for c in self.columns:
            if c in self._other:
                arrays.append(pa.array(self._other[c][: self.n], type=pa.string()))
            elif c in BOOL_COLUMNS:
                arrays.append(pa.array(self._float[c][: self.n], type=pa.bool_()))
            else:
                arrays.append(pa.array(self._float[c][: self.n], type=pa.float64()))
        return pa.Table.from_arrays(arrays, names=self.columns)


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


def write_run(directory: Path, table: pa.Table, metadata: dict[str, Any]) -> None:
    """Write ``log.parquet`` and ``run.json`` into ``directory`` (which must exist)."""
    pq.write_table(table, directory / LOG_FILE, compression="zstd")
    (directory / META_FILE).write_text(dumps_json(metadata))
