"""AS - NAS over the seeds of each factor combination of a sweep, with its 95 % interval.

Cells that differ only by their seed are one factor combination: their AS - NAS pairs
(:func:`armswing.sweep.pairs.paired_differences`: same factors and seed, both ``ok``)
give the combination's median and interval, as :mod:`armswing.evaluation.intervals`
computes them for ``armswing compare --seeds``. A sweep without seeds has none.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from armswing.evaluation.intervals import Interval, difference_verdict, seed_interval
from armswing.sweep.pairs import Row, paired_differences


@dataclass(frozen=True)
class CombinationInterval:
    """One factor combination's AS - NAS of one metric over its seeds."""

    factors: dict[str, Any]
    metric: str
    interval: Interval
    failed: int
    """Seeds of the combination left out: a run of the pair not ok, or the metric not finite."""


def has_seeds(rows: Sequence[Row], factors: Sequence[str]) -> bool:
    """Whether some factor combination of ``rows`` was run with more than one seed."""
    seeds: dict[tuple[Any, ...], set[Any]] = {}
    for r in rows:
        if r.get("seed") is not None:
            key = (r["scenario"], *(r.get(f) for f in factors))
            seeds.setdefault(key, set()).add(r["seed"])
    return any(len(s) > 1 for s in seeds.values())


def combination_intervals(
    rows: Sequence[Row], factors: Sequence[str], metric: str
) -> list[CombinationInterval]:
    """Per factor combination (in the order of its first AS row), AS - NAS of ``metric``."""

    def key(r: Row) -> tuple[Any, ...]:
        return tuple(r.get(f) for f in factors)

    diffs: dict[tuple[Any, ...], list[float]] = {}
    seeds: dict[tuple[Any, ...], int] = {}
    for r in rows:
        if r["scenario"] == "AS":
            diffs.setdefault(key(r), [])
            seeds[key(r)] = seeds.get(key(r), 0) + 1
    for r, d in paired_differences(rows, factors, metric):
        diffs[key(r)].append(d)
    return [
        CombinationInterval(
            dict(zip(factors, k, strict=True)), metric, seed_interval(d), seeds[k] - len(d)
        )
        for k, d in diffs.items()
    ]


def combinations_html(rows: Sequence[Row], factors: Sequence[str], metrics: Sequence[str]) -> str:
    """A table: per factor combination, each metric's AS - NAS median [95 % interval] (n)."""
    by_metric = [combination_intervals(rows, factors, m) for m in metrics]
    if not by_metric or not by_metric[0]:
        return ""
    head = "".join(f"<th>{html.escape(f)}</th>" for f in factors) or "<th>combination</th>"
    head += "".join(f"<th>{html.escape(m)}</th>" for m in metrics)
    body = []
    for k, first in enumerate(by_metric[0]):
        cells = "".join(f"<td>{html.escape(str(v))}</td>" for v in first.factors.values())
        cells = cells or "<td>(all cells)</td>"
        for intervals in by_metric:
            c = intervals[k]
            cells += (
                f"<td>{html.escape(c.interval.text())} (n = {c.interval.n}"
                + (f", {c.failed} left out" if c.failed else "")
                + f"): {html.escape(difference_verdict(c.interval))}</td>"
            )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def combinations_summary(
    rows: Sequence[Row], factors: Sequence[str], metrics: Sequence[str]
) -> list[dict[str, Any]]:
    """The same as data, for effects.json."""
    return [
        {
            "factors": c.factors,
            "metric": c.metric,
            **c.interval.to_dict(),
            "left_out": c.failed,
            "verdict": difference_verdict(c.interval),
        }
        for m in metrics
        for c in combination_intervals(rows, factors, m)
    ]


__all__ = [
    "CombinationInterval",
    "combination_intervals",
    "combinations_html",
    "combinations_summary",
    "has_seeds",
]
