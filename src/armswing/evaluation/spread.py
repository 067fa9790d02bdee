"""The headline numbers over noise seeds: per metric, AS, NAS, AS - NAS and AS vs NAS.

From the rows of a seeds sweep (one row per scenario and seed, as
:func:`armswing.sweep.cell.run_cell` gives them), :func:`profile_spread` forms each
metric's median and 95 % interval (:mod:`armswing.evaluation.intervals`) per scenario,
and of the paired AS - NAS difference and relative change. A seed whose run is not
``ok`` (fell, no take-off, error, any other status) is left out of every interval it
would enter, and listed in :attr:`ProfileSpread.failed`. Pure functions; the claims of
the report get their "no clear difference" from :func:`claim_spread`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from armswing.evaluation.intervals import (
    LEVEL,
    METHOD,
    NO_CLEAR_DIFFERENCE,
    PAIRING,
    Interval,
    difference_verdict,
    paired_differences,
    paired_relative_changes,
    seed_interval,
)
from armswing.evaluation.tables import Table

SCENARIOS = ("AS", "NAS")

Row = Mapping[str, Any]


@dataclass(frozen=True)
class SeedsSetup:
    """How the seeds were run: their number, the measurement noise, the interval method."""

    n_seeds: int
    noise: Mapping[str, float]
    level: float = LEVEL
    method: str = METHOD
    pairing: str = PAIRING

    def to_dict(self) -> dict[str, Any]:
        return {
            "n_seeds": self.n_seeds,
            "noise": dict(self.noise),
            "level": self.level,
            "interval": self.method,
            "pairing": self.pairing,
        }


@dataclass(frozen=True)
class ProfileSpread:
    """One profile's metrics over the seeds.

    Attributes:
        seeds: The seeds run.
        scenarios: ``{"AS": {metric: Interval}, "NAS": {...}}`` over that scenario's ok seeds.
        difference: ``{metric: Interval}`` of AS - NAS, paired by seed, both ok.
        change: ``{metric: Interval}`` of (AS - NAS) / |NAS|, paired likewise.
        failed: ``{scenario: {seed: status}}`` of every seed whose run is not ok.
    """

    seeds: tuple[int, ...]
    scenarios: Mapping[str, Mapping[str, Interval]]
    difference: Mapping[str, Interval]
    change: Mapping[str, Interval]
    failed: Mapping[str, Mapping[int, str]]

    def to_dict(self) -> dict[str, Any]:
        """The ``spread`` entry of a profile in metrics.json."""

        def block(intervals: Mapping[str, Interval]) -> dict[str, Any]:
            return {k: v.to_dict() for k, v in intervals.items()}

        return {
            "seeds": list(self.seeds),
            **{s: block(self.scenarios[s]) for s in self.scenarios},
            "difference": block(self.difference),
            "change": block(self.change),
            "failed": {s: {str(k): v for k, v in f.items()} for s, f in self.failed.items()},
        }


def _value(row: Row, metric: str) -> float:
    value = row.get(metric)
    if isinstance(value, bool):
        return float(value)
    return float(value) if isinstance(value, int | float) else math.nan


def metric_by_seed(rows: Iterable[Row], scenario: str, metric: str) -> dict[int, float]:
    """``{seed: value}`` of the ok rows of ``scenario``."""
    return {
        int(r["seed"]): _value(r, metric)
        for r in rows
        if r["scenario"] == scenario and r["status"] == "ok"
    }


def profile_spread(rows: Sequence[Row], metrics: Sequence[str]) -> ProfileSpread:
    """Every metric's intervals over the seeds of ``rows`` (see the module docstring).

    Raises:
        ValueError: A row has no seed, or two rows have the same scenario and seed.
    """
    seen: set[tuple[str, int]] = set()
    for r in rows:
        if r.get("seed") is None:
            raise ValueError(f"row {r.get('cell_id', '?')} has no seed: not a seeds sweep")
        key = (str(r["scenario"]), int(r["seed"]))
        if key in seen:
            raise ValueError(f"two rows of scenario {key[0]} and seed {key[1]}")
        seen.add(key)
    scenarios: dict[str, dict[str, Interval]] = {s: {} for s in SCENARIOS}
    difference: dict[str, Interval] = {}
    change: dict[str, Interval] = {}
    for metric in metrics:
        by_seed = {s: metric_by_seed(rows, s, metric) for s in SCENARIOS}
        for s in SCENARIOS:
            scenarios[s][metric] = seed_interval(list(by_seed[s].values()))
        difference[metric] = seed_interval(paired_differences(by_seed["AS"], by_seed["NAS"]))
        change[metric] = seed_interval(paired_relative_changes(by_seed["AS"], by_seed["NAS"]))
    failed = {
        s: {
            int(r["seed"]): str(r["status"])
            for r in sorted(rows, key=lambda r: int(r["seed"]))
            if r["scenario"] == s and r["status"] != "ok"
        }
        for s in SCENARIOS
    }
    seeds = tuple(sorted({int(r["seed"]) for r in rows}))
    return ProfileSpread(seeds, scenarios, difference, change, failed)


# ------------------------------------------------------------------------ claims

CLAIM_QUANTITIES: dict[str, tuple[str, str, str]] = {
    "Agility: HDMA": ("hdma_m_per_s", "change", "AS higher"),
    "Stability: stabilization time": ("stabilization_time_s", "difference", "AS lower"),
    "Stability: TLSE of vx ": ("tlse_vx_sum_m_per_s", "change", "AS lower"),
    "Stability: TLSE of vz ": ("tlse_vz_sum_m_per_s", "change", "AS lower"),
    "Stability: TLSE of pitch": ("tlse_pitch_sum_n_m_s", "change", "AS lower"),
    "Energy: total joint work": ("energy_total_j", "change", "AS lower"),
    # legs + trunk saved minus arms spent = NAS total - AS total: AS - NAS of the total
    "Energy: legs and trunk save": ("energy_total_j", "difference", "AS lower"),
}
"""Which AS - NAS interval decides each claim of the report (by the claim's opening), and
the paper's direction."""


@dataclass(frozen=True)
class ClaimSpread:
    """One claim's AS - NAS over the seeds.

    Attributes:
        text: ``AS vs NAS +0.46 [-0.79, +1.7] %, n = 5: no clear difference``.
        clear: Whether its interval excludes 0.
        agrees: Whether, clear of 0, it goes the paper's way (False when not clear).
    """

    text: str
    clear: bool
    agrees: bool


def claim_spread(claim: str, spread: ProfileSpread) -> ClaimSpread | None:
    """The seeds' verdict on ``claim`` (a claim text of the report); None if none applies."""
    found = [q for opening, q in CLAIM_QUANTITIES.items() if claim.startswith(opening)]
    if not found:
        return None
    metric, kind, paper_way = found[0]
    intervals = spread.change if kind == "change" else spread.difference
    interval = intervals.get(metric)
    if interval is None:
        return None
    what = "AS vs NAS" if kind == "change" else "AS - NAS"
    if kind == "change":
        value = interval.text(3, 100.0, " %", sign=True)
    else:
        value = interval.text(3, 1.0, f" {_unit(metric)}", sign=True)
    verdict = difference_verdict(interval)
    return ClaimSpread(
        f"{what} {value}, n = {interval.n}: {verdict}",
        clear=verdict != NO_CLEAR_DIFFERENCE,
        agrees=verdict == paper_way,
    )


UNITS = (("_m_per_s", "m/s"), ("_n_m_s", "N m s"), ("_s", "s"), ("_j", "J"), ("_m", "m"))
"""Unit of a metric by the end of its name, the longest ending first."""


def _unit(metric: str) -> str:
    return next((unit for suffix, unit in UNITS if metric.endswith(suffix)), "")


# ------------------------------------------------------------------------ table

KEY_METRICS: tuple[tuple[str, str], ...] = (
    ("hdma_m_per_s", "HDMA [m/s]"),
    ("reached_height_m", "reached height [m]"),
    ("distance_m", "distance [m]"),
    ("stabilization_time_s", "stabilization time [s]"),
    ("settling_time_past_plan_s", "settling past the plan [s]"),
    ("tlse_vx_sum_m_per_s", "TLSE vx, sum [m/s]"),
    ("tlse_vz_sum_m_per_s", "TLSE vz, sum [m/s]"),
    ("tlse_pitch_sum_n_m_s", "TLSE pitch moment, sum [N m s]"),
    ("energy_total_j", "joint work, push-off to rest [J]"),
    ("energy_arms_j", "joint work, arms [J]"),
    ("energy_legs_trunk_j", "joint work, legs + trunk [J]"),
    ("peak_grf_landing_per_weight", "peak landing force [body weights]"),
)
"""The metrics of the seeds table, with their labels."""


def _failed_text(spread: ProfileSpread) -> str:
    parts = [
        f"{s} seed {k}: {status}"
        for s in SCENARIOS
        for k, status in spread.failed.get(s, {}).items()
    ]
    return "; ".join(parts) if parts else "none"


def spread_table(spread: ProfileSpread, setup: SeedsSetup, profile: str = "") -> Table:
    """The key metrics over the seeds: median [2.5 %, 97.5 %] per scenario and AS - NAS."""
    rows: list[tuple[str, ...]] = []
    for metric, label in KEY_METRICS:
        a, b = spread.scenarios["AS"].get(metric), spread.scenarios["NAS"].get(metric)
        d, c = spread.difference.get(metric), spread.change.get(metric)
        if a is None or b is None or d is None or c is None:
            continue
        rows.append(
            (
                label,
                a.text(),
                b.text(),
                d.text(sign=True),
                c.text(3, 100.0, " %", sign=True),
                f"{a.n}, {b.n}, {d.n}",
                difference_verdict(d),
            )
        )
    noise = ", ".join(f"{k} = {v:g}" for k, v in setup.noise.items() if v > 0.0) or "none"
    return Table(
        key=f"seeds_{profile}" if profile else "seeds",
        title=f"Over {setup.n_seeds} noise seeds: median [95 % interval]"
        + (f" [controller: {profile}]" if profile else ""),
        columns=(
            "Quantity",
            "AS",
            "NAS",
            "AS - NAS",
            "AS vs NAS",
            "n (AS, NAS, pairs)",
            "AS - NAS verdict",
        ),
        rows=tuple(rows),
        notes=(
            f"Measurement noise (standard deviations): {noise}; seeds {list(spread.seeds)}.",
            f"Interval: {setup.method}; AS - NAS: {setup.pairing}. With fewer than 40 seeds "
            "the interval is the smallest and largest value.",
            f"Runs left out (not ok): {_failed_text(spread)}.",
        ),
    )


__all__ = [
    "CLAIM_QUANTITIES",
    "KEY_METRICS",
    "ClaimSpread",
    "ProfileSpread",
    "SeedsSetup",
    "claim_spread",
    "metric_by_seed",
    "profile_spread",
    "spread_table",
]
