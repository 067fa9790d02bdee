"""The margin check: does each jump land on any machine, and how far do its results spread?

A jump with margin lands whatever the last bit of its arithmetic: under a few seeds of
tiny sensor noise (by default 1e-4 rad on the joint positions, an encoder's resolution)
and under each OpenBLAS kernel an x86-64 machine may pick (``OPENBLAS_CORETYPE`` =
Haswell, Sandybridge, Prescott, each in processes of its own, since OpenBLAS reads it
when it loads). :func:`margin_runs` lists the runs: each built-in robot's nominal AS and
NAS jump (:data:`NOMINAL_TARGETS`) and a 3-jump series on Purple; :func:`run_margin`
runs one; :func:`execute` runs a list on worker processes, grouped by core type;
:func:`spreads` gives, per jump, whether every variant landed and the spread (max - min)
of the reached height and distance. ``benchmarks/margins.py`` (``make margins``) prints
it all as JSON; tests/robot/test_margins.py runs a fast subset (noise seeds only).

The goal (issue "The same answer on every machine"): every run lands, and each jump's
reached height and distance spread less than :data:`SPREAD_GOAL_M`.
"""

from __future__ import annotations

import math
import multiprocessing
import os
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any

NOMINAL_TARGETS: dict[str, tuple[float, float]] = {
    "purple": (0.15, 0.10),
    "minibiped": (0.08, 0.05),
    "icub": (0.05, 0.033),
}
"""Each built-in robot's nominal jump (height_m, distance_m): Purple's is the paper's, the
others' are what their tests jump (tests/robot)."""

SERIES_TARGET = ("purple", 3, 0.10, 0.10)
"""The series of the check: (robot, jumps, height_m, distance_m) of each jump."""

CORE_TYPES = ("Haswell", "Sandybridge", "Prescott")
"""OpenBLAS kernels any x86-64 machine with AVX2 can run (``OPENBLAS_CORETYPE``)."""

NOISE_Q_RAD = 1e-4
"""The sensor noise of the seeded variants: joint positions, std [rad]."""

SPREAD_GOAL_M = 0.005
"""Goal: each jump's reached height and distance spread (max - min) below this [m]."""


@dataclass(frozen=True)
class MarginRun:
    """One run of the margin check.

    Attributes:
        robot: A built-in robot's name.
        scenario: ``"AS"`` or ``"NAS"``.
        height_m, distance_m: The target of each jump [m].
        jump_count: Jumps (1: one jump; more: a series).
        noise_seed: Seed of the sensor noise (None: no noise).
        noise_q_rad: Joint position noise, std [rad] (with a seed).
        core_type: ``OPENBLAS_CORETYPE`` of the process (None: the machine's own choice).
    """

    robot: str
    scenario: str
    height_m: float
    distance_m: float
    jump_count: int = 1
    noise_seed: int | None = None
    noise_q_rad: float = NOISE_Q_RAD
    core_type: str | None = None

    @property
    def jump(self) -> str:
        """The jump this run is a variant of (the key of :func:`spreads`)."""
        series = f" x{self.jump_count}" if self.jump_count > 1 else ""
        return f"{self.robot} {self.scenario}{series}"

    @property
    def variant(self) -> str:
        """How this run differs from the nominal one."""
        if self.noise_seed is not None:
            return f"noise seed {self.noise_seed}"
        return f"OPENBLAS_CORETYPE={self.core_type}" if self.core_type else "nominal"

    def config(self) -> Any:
        """The run's :class:`~armswing.experiment.config.JumpConfig`."""
        from armswing.experiment.config import JumpConfig

        perturbation: dict[str, Any] = {}
        if self.noise_seed is not None:
            perturbation = {
                "noise": {"joint_position_rad": self.noise_q_rad, "seed": self.noise_seed}
            }
        return JumpConfig(
            scenario=self.scenario,
            robot=self.robot,
            height_m=self.height_m,
            distance_m=self.distance_m,
            jump_count=self.jump_count,
            perturbation=perturbation,  # type: ignore[arg-type]  # a table, read by the config
        )


def margin_runs(
    seeds: Iterable[int] = range(5),
    core_types: Iterable[str] = CORE_TYPES,
    robots: Iterable[str] = tuple(NOMINAL_TARGETS),
    scenarios: Sequence[str] = ("AS", "NAS"),
    series: bool = True,
    noise_q_rad: float = NOISE_Q_RAD,
) -> list[MarginRun]:
    """The runs of the check: per robot and scenario the nominal jump, each noise seed and
    each core type; the same for the series (one scenario per robot listed, both here)."""
    seeds, core_types = tuple(seeds), tuple(core_types)
    jumps = [
        MarginRun(robot, scenario, *NOMINAL_TARGETS[robot])
        for robot in robots
        for scenario in scenarios
    ]
    if series:
        robot, count, h, d = SERIES_TARGET
        jumps += [MarginRun(robot, s, h, d, jump_count=count) for s in scenarios]
    runs = []
    for nominal in jumps:
        runs.append(nominal)
        runs += [
            MarginRun(**{**asdict(nominal), "noise_seed": k, "noise_q_rad": noise_q_rad})
            for k in seeds
        ]
        runs += [MarginRun(**{**asdict(nominal), "core_type": c}) for c in core_types]
    return runs


def run_margin(run: MarginRun) -> dict[str, Any]:
    """Run ``run`` in this process; its row: the run's fields, landed or not and why (took
    off, did not fall, came to rest), its status (which also says when it landed off its
    target), the reached height and distance (of a series: its highest jump's height and
    its total distance, and each jump's) and the QP fallbacks."""
    from armswing.experiment.runner import run_jump

    core = os.environ.get("OPENBLAS_CORETYPE")
    if run.core_type is not None and core != run.core_type:
        raise RuntimeError(
            f"run_margin: {run.variant} needs a process started with it (this one has "
            f"OPENBLAS_CORETYPE={core}); use execute()"
        )
    result = run_jump(run.config()).metadata
    res = result["result"]
    row: dict[str, Any] = {**asdict(run), "jump": run.jump, "variant": run.variant}
    row["landed"] = bool(res["took_off"] and not res["fell"] and res["end"] == "rest")
    row["end"] = "fell" if res["fell"] else res["end"] if res["took_off"] else "no_takeoff"
    row["status"] = str(res["status"])  # landed, a run may still be off its target
    row["height_m"] = float(res["height_m"])
    row["distance_m"] = float(res["distance_m"])
    row["qp_fallbacks"] = int(res["qp_fallbacks"])
    row["time_to_rest_s"] = res["time_to_rest_s"]
    series = result.get("series")
    if series is not None:
        jumps = series["jumps"]
        row["jumps_done"] = len(jumps)
        row["jump_heights_m"] = [float(j["height_m"]) for j in jumps]
        row["jump_distances_m"] = [float(j["distance_m"]) for j in jumps]
        row["landed"] = row["landed"] and len(jumps) == run.jump_count
    return row


def _group_env(core_type: str | None) -> dict[str, str]:
    """The environment of a group's worker processes: the core type set, or the
    machine's own kernel choice (both variables unset, as a user's machine has them)."""
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    if core_type is not None:
        env["OPENBLAS_CORETYPE"] = core_type
    return env


def execute(runs: Sequence[MarginRun], workers: int = 2) -> list[dict[str, Any]]:
    """Run ``runs`` on ``workers`` processes (spawned, so each core type's group gets
    processes that load OpenBLAS with it); rows in the order of ``runs``."""
    rows: dict[int, dict[str, Any]] = {}
    groups: dict[str | None, list[int]] = {}
    for i, run in enumerate(runs):
        groups.setdefault(run.core_type, []).append(i)
    context = multiprocessing.get_context("spawn")
    saved = dict(os.environ)
    try:
        for core_type, indices in groups.items():
            os.environ.clear()
            os.environ.update(_group_env(core_type))  # what the spawned workers inherit
            with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
                group = list(pool.map(run_margin, [runs[i] for i in indices]))
            rows.update(zip(indices, group, strict=True))
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return [rows[i] for i in range(len(runs))]


def spreads(rows: Iterable[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per jump (:attr:`MarginRun.jump`): how many variants ran and landed, the ones that
    did not, and the reached height and distance's min, max and spread over the landed
    variants [m] (``spread_ok``: both spreads below :data:`SPREAD_GOAL_M`)."""
    out: dict[str, dict[str, Any]] = {}
    for row in rows:
        entry = out.setdefault(
            row["jump"], {"runs": 0, "landed": 0, "not_landed": [], "h": [], "d": []}
        )
        entry["runs"] += 1
        if row["landed"]:
            entry["landed"] += 1
            entry["h"].append(row["height_m"])
            entry["d"].append(row["distance_m"])
        else:
            entry["not_landed"].append(f"{row['variant']}: {row['end']}")
    for entry in out.values():
        for key, name in (("h", "height"), ("d", "distance")):
            values = entry.pop(key)
            low, high = (min(values), max(values)) if values else (math.nan, math.nan)
            entry[f"{name}_min_m"], entry[f"{name}_max_m"] = low, high
            entry[f"{name}_spread_m"] = high - low
        entry["all_landed"] = entry["landed"] == entry["runs"]
        entry["spread_ok"] = bool(
            entry["height_spread_m"] < SPREAD_GOAL_M and entry["distance_spread_m"] < SPREAD_GOAL_M
        )
    return out


__all__ = [
    "CORE_TYPES",
    "NOISE_Q_RAD",
    "NOMINAL_TARGETS",
    "SPREAD_GOAL_M",
    "MarginRun",
    "execute",
    "margin_runs",
    "run_margin",
    "spreads",
]
