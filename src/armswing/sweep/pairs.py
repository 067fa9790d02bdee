"""The AS - NAS pairs of a sweep's rows: each AS cell with the NAS cell of the same factor
values and seed, both ``ok`` (what :mod:`armswing.sweep.report`'s effect maps and
:mod:`armswing.sweep.seed_intervals`' intervals are made of)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

Row = dict[str, Any]


def paired_differences(
    rows: Sequence[Row], factors: Sequence[str], metric: str
) -> list[tuple[Row, float]]:
    """(the AS row, AS minus NAS) for every AS/NAS pair with the same factors and seed,
    both ``ok`` and the metric finite in both."""

    def key(r: Row) -> tuple[Any, ...]:
        return (*(r.get(f) for f in factors), r.get("seed"))

    nas = {key(r): r for r in rows if r["scenario"] == "NAS"}
    out = []
    for r in rows:
        if r["scenario"] != "AS":
            continue
        other = nas.get(key(r))
        if other is None or r["status"] != "ok" or other["status"] != "ok":
            continue
        a, b = r.get(metric), other.get(metric)
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
            continue
        out.append((r, float(a) - float(b)))
    return out


__all__ = ["Row", "paired_differences"]
