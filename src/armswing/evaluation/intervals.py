"""Median and 95 % interval of a metric over noise seeds, and of the AS - NAS difference.

Pure functions of numbers; no I/O. The interval is the seeds' **empirical 2.5 % and
97.5 % quantiles** (Hyndman and Fan's type 1, the inverted empirical CDF: both bounds are
values some seed gave, never an interpolation), beside the seeds' median:

- What it answers: how far one run (the nominal headline is one run) can move under the
  sensor noise, i.e. the spread of single-run outcomes, not the uncertainty of the median.
- Why not a percentile bootstrap of the median: with 5 seeds its 2.5 % and 97.5 %
  points are the smallest and largest value anyway (a resampled median of 5 equals the
  smallest value with probability 0.058 > 0.025), it adds a random-number generator and a
  resample count to every number, and its coverage is poor at such small N.
- With fewer than 40 seeds the bounds are the smallest and the largest value; so a
  difference is "clear" only if every seed's difference has the same sign (conservative,
  as it should be with 5 seeds). Linear interpolation (numpy's default) would pull the
  bounds inwards and call a difference clear although one seed went the other way.

AS - NAS is **paired by seed**: seed k of AS minus seed k of NAS. The same seed gives the
same noise draws tick by tick in both scenarios (the robot, hence the draw sizes, is the
same), so the pair shares its random numbers, and a paired difference is exactly what one
nominal AS-vs-NAS comparison is, once per seed. A pair counts only if both runs are ok.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

LEVEL = 0.95
"""The coverage of the interval: the 2.5 % and 97.5 % quantiles."""

METHOD = "empirical 2.5 % and 97.5 % quantiles of the seeds (type 1: observed values)"
"""How the interval is computed, as written into metrics.json."""

PAIRING = "AS seed k minus NAS seed k, both runs ok"
"""How AS - NAS is formed, as written into metrics.json."""

NO_CLEAR_DIFFERENCE = "no clear difference"


@dataclass(frozen=True)
class Interval:
    """The median and the 95 % interval of values over seeds.

    Attributes:
        median: The seeds' median (nan when ``n`` is 0).
        low: The 2.5 % quantile (nan when ``n`` is 0).
        high: The 97.5 % quantile (nan when ``n`` is 0).
        n: How many seeds' values it is made of.
    """

    median: float
    low: float
    high: float
    n: int

    def contains_zero(self) -> bool:
        """Whether 0 lies in ``[low, high]`` (True when there is no value: nothing is clear)."""
        return self.n == 0 or self.low <= 0.0 <= self.high

    def to_dict(self) -> dict[str, float | int]:
        """``{"median", "low", "high", "n"}`` (nan written as null by metrics.json)."""
        return {"median": self.median, "low": self.low, "high": self.high, "n": self.n}

    def text(self, digits: int = 4, scale: float = 1.0, unit: str = "", sign: bool = False) -> str:
        """``0.294 [0.291, 0.297]`` (values times ``scale``, ``unit`` after the bracket,
        ``sign``: a + before positive values, for differences)."""
        if self.n == 0:
            return "n/a"
        f = f"{'+' if sign else ''}.{digits}g"
        m, lo, hi = (scale * x for x in (self.median, self.low, self.high))
        return f"{m:{f}} [{lo:{f}}, {hi:{f}}]{unit}"


EMPTY = Interval(math.nan, math.nan, math.nan, 0)


def _quantile_type1(ordered: np.ndarray, p: float) -> float:
    """The smallest value whose empirical CDF reaches ``p`` (``ordered`` sorted, p in (0, 1))."""
    k = max(math.ceil(p * ordered.size - 1e-9), 1)  # 0.025 * 40 is 1.0000000000000002
    return float(ordered[k - 1])


def seed_interval(values: Sequence[float], level: float = LEVEL) -> Interval:
    """The median and the ``level`` interval of ``values`` (non-finite values left out).

    Raises:
        ValueError: ``level`` is not in (0, 1).
    """
    if not 0.0 < level < 1.0:
        raise ValueError(f"interval level must be in (0, 1), got {level!r}")
    x = np.sort(np.array([v for v in values if math.isfinite(v)], dtype=float))
    if x.size == 0:
        return EMPTY
    tail = (1.0 - level) / 2.0
    return Interval(
        median=float(np.median(x)),
        low=_quantile_type1(x, tail),
        high=_quantile_type1(x, 1.0 - tail),
        n=int(x.size),
    )


def paired_differences(
    as_by_seed: Mapping[int, float], nas_by_seed: Mapping[int, float]
) -> list[float]:
    """AS - NAS for every seed both give a finite value of, in seed order."""
    return [
        as_by_seed[k] - nas_by_seed[k]
        for k in sorted(set(as_by_seed) & set(nas_by_seed))
        if math.isfinite(as_by_seed[k]) and math.isfinite(nas_by_seed[k])
    ]


def paired_relative_changes(
    as_by_seed: Mapping[int, float], nas_by_seed: Mapping[int, float]
) -> list[float]:
    """(AS - NAS) / |NAS| for every seed both give a finite value of (NAS 0 left out)."""
    return [
        (as_by_seed[k] - nas_by_seed[k]) / abs(nas_by_seed[k])
        for k in sorted(set(as_by_seed) & set(nas_by_seed))
        if math.isfinite(as_by_seed[k]) and math.isfinite(nas_by_seed[k]) and nas_by_seed[k] != 0.0
    ]


def difference_verdict(interval: Interval) -> str:
    """``"no clear difference"`` when the difference's interval holds 0, else
    ``"AS higher"`` or ``"AS lower"``."""
    if interval.contains_zero():
        return NO_CLEAR_DIFFERENCE
    return "AS higher" if interval.low > 0.0 else "AS lower"


__all__ = [
    "EMPTY",
    "LEVEL",
    "METHOD",
    "NO_CLEAR_DIFFERENCE",
    "PAIRING",
    "Interval",
    "difference_verdict",
    "paired_differences",
    "paired_relative_changes",
    "seed_interval",
]
