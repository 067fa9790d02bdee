"""The paper's controller over its tunings: a sweep of the ``paper`` profile's ``[wbc]``
settings, summarised per tuning.

A **tuning** is one sample of the sweep: the cells with the same factor values, in both
scenarios and every seed. Per scenario, a tuning

- **lands** when every seed's run took off and did not fall (status ``ok``,
  ``not_at_rest`` or ``off_target``: :data:`LANDED`);
- **comes to rest** when every seed's run is ``ok`` (at rest within the time-out, on
  target).

Within the tunings where AS and NAS both come to rest, each of the paper's claims
(:data:`CLAIMS`) is computed from the tuning's AS and NAS means over its seeds, and
summarised by its distribution over the tunings and the fraction of tunings in which it
holds in direction and in magnitude. :func:`importance` says which settings decide an
outcome (the difference of its rate between the upper and the lower half of a setting's
values), and :func:`best_tuning` picks the tuning of :data:`BEST_TUNING_CRITERION`. Pure
functions of a sweep's rows.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from armswing.evaluation import paper
from armswing.sweep.wbc_factors import is_wbc_factor, with_wbc_setting

Row = dict[str, Any]

LANDED = ("ok", "not_at_rest", "off_target")
"""The statuses of a run that took off and did not fall."""
AT_REST = ("ok",)
"""The statuses of a run that came to rest (on target, within the time-out)."""

BEST_TUNING_CRITERION = (
    "the shortest NAS sagittal stabilization time (stabilization_time_sagittal_s, the mean "
    "over the seeds) among the tunings where AS and NAS both come to rest (status ok) in "
    "every seed; ties: the shortest AS sagittal stabilization time, then the first sample"
)
"""How :func:`best_tuning` chooses, stated before the study ran."""


@dataclass(frozen=True)
class Tuning:
    """One sample of a tuning sweep: its factor values and its rows per scenario."""

    index: int
    factors: dict[str, Any]
    as_rows: tuple[Row, ...]
    nas_rows: tuple[Row, ...]

    @property
    def as_lands(self) -> bool:
        return _all(self.as_rows, LANDED)

    @property
    def nas_lands(self) -> bool:
        return _all(self.nas_rows, LANDED)

    @property
    def as_rests(self) -> bool:
        return _all(self.as_rows, AT_REST)

    @property
    def nas_rests(self) -> bool:
        return _all(self.nas_rows, AT_REST)

    @property
    def both_rest(self) -> bool:
        return self.as_rests and self.nas_rests

    def mean(self, scenario: str, metric: str) -> float:
        """The mean of ``metric`` over the seeds of ``scenario`` (nan if none is finite)."""
        rows = self.as_rows if scenario == "AS" else self.nas_rows
        return seed_mean(rows, metric)


def _all(rows: Sequence[Row], statuses: Sequence[str]) -> bool:
    return bool(rows) and all(r["status"] in statuses for r in rows)


def seed_mean(rows: Sequence[Row], metric: str) -> float:
    """The mean of the finite values of ``metric`` in ``rows`` (nan if none)."""
    values = [float(v) for r in rows if (v := r.get(metric)) is not None and math.isfinite(v)]
    return float(np.mean(values)) if values else math.nan


def group_tunings(rows: Sequence[Row], factors: Sequence[str]) -> list[Tuning]:
    """The tunings of ``rows`` in the order of their first row; only those with both an AS
    and a NAS row (an unfinished sweep's partial tunings are left out)."""
    groups: dict[tuple[Any, ...], tuple[list[Row], list[Row]]] = {}
    for r in sorted(rows, key=lambda r: r["cell_index"]):
        key = tuple(r.get(f) for f in factors)
        as_rows, nas_rows = groups.setdefault(key, ([], []))
        (as_rows if r["scenario"] == "AS" else nas_rows).append(r)
    out: list[Tuning] = []
    for key, (as_rows, nas_rows) in groups.items():
        if as_rows and nas_rows:
            factor_values = dict(zip(factors, key, strict=True))
            out.append(Tuning(len(out), factor_values, tuple(as_rows), tuple(nas_rows)))
    return out


@dataclass(frozen=True)
class Fractions:
    """Fractions of the tunings (of ``tunings``) with each outcome."""

    tunings: int
    as_lands: float
    nas_lands: float
    both_land: float
    as_rests: float
    nas_rests: float
    both_rest: float


def outcome_fractions(tunings: Sequence[Tuning]) -> Fractions:
    """How many tunings land and come to rest, per scenario and both (nan if none)."""

    def rate(test: Callable[[Tuning], bool]) -> float:
        return float(np.mean([test(t) for t in tunings])) if tunings else math.nan

    return Fractions(
        tunings=len(tunings),
        as_lands=rate(lambda t: t.as_lands),
        nas_lands=rate(lambda t: t.nas_lands),
        both_land=rate(lambda t: t.as_lands and t.nas_lands),
        as_rests=rate(lambda t: t.as_rests),
        nas_rests=rate(lambda t: t.nas_rests),
        both_rest=rate(lambda t: t.both_rest),
    )


def relative_change(as_value: float, nas_value: float) -> float:
    """(AS - NAS) / |NAS|; nan if NAS is 0 or either is not finite."""
    if not (math.isfinite(as_value) and math.isfinite(nas_value)) or nas_value == 0.0:
        return math.nan
    return (as_value - nas_value) / abs(nas_value)


def _ratio(as_value: float, nas_value: float) -> float:
    if not (math.isfinite(as_value) and math.isfinite(nas_value)) or nas_value <= 0.0:
        return math.nan
    return as_value / nas_value


Means = Callable[[str, str], float]
"""(scenario, metric) -> the tuning's mean over its seeds."""


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims as a number per tuning, and when it holds.

    Attributes:
        key: A name for effects.json.
        label: The quantity in words, with its unit.
        paper: What the paper claims.
        value: The quantity of a tuning from its means.
        direction: Whether a value holds in direction (None: the claim has no direction).
        magnitude: Whether a value reaches the claimed size (None: no size claimed).
        relative: The value is a relative change (shown in per cent).
    """

    key: str
    label: str
    paper: str
    value: Callable[[Means], float]
    direction: Callable[[float], bool] | None
    magnitude: Callable[[float], bool] | None
    relative: bool = False


def _legs_saved(m: Means) -> float:
    return m("NAS", "energy_legs_trunk_j") - m("AS", "energy_legs_trunk_j")


def _arms_spent(m: Means) -> float:
    return m("AS", "energy_arms_j") - m("NAS", "energy_arms_j")


def _tlse(name: str, metric: str) -> Claim:
    return Claim(
        f"tlse_{name}_change",
        f"TLSE {name} change, AS vs NAS ({metric})",
        "lower with AS (Table II)",
        lambda m: relative_change(m("AS", metric), m("NAS", metric)),
        lambda v: v < 0.0,
        None,
        relative=True,
    )


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "hdma_change",
        "HDMA change, AS vs NAS (relative)",
        f"+{paper.PAPER_AGILITY_GAIN:.0%} (abstract, sec. V-A)",
        lambda m: relative_change(m("AS", "hdma_m_per_s"), m("NAS", "hdma_m_per_s")),
        lambda v: v > 0.0,
        lambda v: v >= paper.PAPER_AGILITY_GAIN,
        relative=True,
    ),
    Claim(
        "stabilization_time_ratio",
        "sagittal stabilization time, AS / NAS",
        f"<= {1.0 / paper.PAPER_STABILIZATION_FACTOR:g} (a factor of two, sec. V-B)",
        lambda m: _ratio(
            m("AS", "stabilization_time_sagittal_s"), m("NAS", "stabilization_time_sagittal_s")
        ),
        lambda v: v < 1.0,
        lambda v: v <= 1.0 / paper.PAPER_STABILIZATION_FACTOR,
    ),
    _tlse("vx", "tlse_vx_sum_m_per_s"),
    _tlse("vz", "tlse_vz_sum_m_per_s"),
    _tlse("pitch", "tlse_pitch_sum_n_m_s"),
    Claim(
        "energy_change",
        "joint work change, AS vs NAS (energy_total_j, relative)",
        f"-{paper.PAPER_ENERGY_REDUCTION:.0%} or more (abstract, sec. V-C)",
        lambda m: relative_change(m("AS", "energy_total_j"), m("NAS", "energy_total_j")),
        lambda v: v < 0.0,
        lambda v: v <= -paper.PAPER_ENERGY_REDUCTION,
        relative=True,
    ),
    Claim(
        "legs_saved_j",
        "legs + trunk work saved, NAS - AS [J]",
        f"{paper.PAPER_LEGS_SAVED_J} J (sec. V-C)",
        _legs_saved,
        None,
        None,
    ),
    Claim(
        "arms_spent_j",
        "arms' work spent, AS - NAS [J]",
        f"{paper.PAPER_ARMS_SPENT_J} J (sec. V-C)",
        _arms_spent,
        None,
        None,
    ),
    Claim(
        "legs_saved_minus_arms_spent_j",
        "legs' saving minus the arms' cost [J]",
        "the legs save more than the arms spend (sec. V-C)",
        lambda m: _legs_saved(m) - _arms_spent(m),
        lambda v: v > 0.0,
        None,
    ),
)
"""The paper's claims (as :func:`armswing.evaluation.claims.paper_claims` checks them),
plus the legs' saving and the arms' cost on their own."""


@dataclass(frozen=True)
class Distribution:
    """Order statistics of some values (nan where there are none)."""

    n: int
    minimum: float
    q1: float
    median: float
    q3: float
    maximum: float


def distribution(values: Sequence[float]) -> Distribution:
    """Min, quartiles (numpy's linear interpolation), median and max of the finite values."""
    x = np.array([v for v in values if math.isfinite(v)], dtype=float)
    if x.size == 0:
        return Distribution(0, *([math.nan] * 5))
    q = np.percentile(x, [0.0, 25.0, 50.0, 75.0, 100.0])
    return Distribution(int(x.size), *(float(v) for v in q))


@dataclass(frozen=True)
class ClaimSummary:
    """One claim over the tunings where both scenarios come to rest.

    Attributes:
        direction_fraction: Of the tunings with a finite value, those where it holds in
            direction (None: no direction).
        magnitude_fraction: Those where it reaches the claimed size (None: no size).
    """

    claim: Claim
    values: Distribution
    direction_fraction: float | None
    magnitude_fraction: float | None


def _fraction(values: Sequence[float], test: Callable[[float], bool] | None) -> float | None:
    if test is None:
        return None
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean([test(v) for v in finite])) if finite else math.nan


def claim_values(tuning: Tuning, claim: Claim) -> float:
    return claim.value(tuning.mean)


def claim_summaries(tunings: Sequence[Tuning]) -> list[ClaimSummary]:
    """Each claim of :data:`CLAIMS` over the tunings where AS and NAS both come to rest."""
    resting = [t for t in tunings if t.both_rest]
    out = []
    for claim in CLAIMS:
        values = [claim_values(t, claim) for t in resting]
        out.append(
            ClaimSummary(
                claim,
                distribution(values),
                _fraction(values, claim.direction),
                _fraction(values, claim.magnitude),
            )
        )
    return out


@dataclass(frozen=True)
class Importance:
    """How an outcome's rate differs between a factor's upper and lower half of values.

    Attributes:
        low_rate, high_rate: The outcome's rate over the tunings with the factor below /
            above the median of its values (the median itself in neither).
        difference: ``high_rate - low_rate``.
    """

    factor: str
    outcome: str
    low_rate: float
    high_rate: float
    low_n: int
    high_n: int

    @property
    def difference(self) -> float:
        return self.high_rate - self.low_rate


OUTCOMES: dict[str, Callable[[Tuning], bool]] = {
    "NAS lands": lambda t: t.nas_lands,
    "AS lands": lambda t: t.as_lands,
    "both come to rest": lambda t: t.both_rest,
}
"""The outcomes :func:`importance` ranks the factors by."""


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def importance(tunings: Sequence[Tuning], factors: Sequence[str], outcome: str) -> list[Importance]:
    """Per numeric factor, the rate of ``outcome`` (:data:`OUTCOMES`) in its lower and
    upper half, the factors ordered by ``|difference|``, largest first (ties: by name)."""
    test = OUTCOMES[outcome]
    out = []
    for f in factors:
        pairs = [(t.factors[f], test(t)) for t in tunings if _is_number(t.factors.get(f))]
        if not pairs:
            continue
        median = float(np.median([v for v, _ in pairs]))
        low = [ok for v, ok in pairs if v < median]
        high = [ok for v, ok in pairs if v > median]
        out.append(
            Importance(
                f,
                outcome,
                float(np.mean(low)) if low else math.nan,
                float(np.mean(high)) if high else math.nan,
                len(low),
                len(high),
            )
        )
    return sorted(
        out,
        key=lambda i: (-abs(i.difference) if math.isfinite(i.difference) else math.inf, i.factor),
    )


def binned_rates(
    tunings: Sequence[Tuning], factor: str, outcome: str, bins: int = 5
) -> tuple[list[float], list[float]]:
    """The rate of ``outcome`` over ``bins`` groups of tunings of about equal size in the
    order of ``factor``'s value: (each group's median value, its rate)."""
    test = OUTCOMES[outcome]
    pairs = sorted(
        (float(t.factors[factor]), test(t)) for t in tunings if _is_number(t.factors.get(factor))
    )
    groups = [g for g in np.array_split(np.arange(len(pairs)), bins) if g.size]
    centres = [float(np.median([pairs[k][0] for k in g])) for g in groups]
    rates = [float(np.mean([pairs[k][1] for k in g])) for g in groups]
    return centres, rates


def best_tuning(tunings: Sequence[Tuning]) -> Tuning | None:
    """The tuning of :data:`BEST_TUNING_CRITERION` (None if no tuning qualifies)."""
    key = "stabilization_time_sagittal_s"
    candidates = [
        t
        for t in tunings
        if t.both_rest and math.isfinite(t.mean("NAS", key)) and math.isfinite(t.mean("AS", key))
    ]
    if not candidates:
        return None
    return min(candidates, key=lambda t: (t.mean("NAS", key), t.mean("AS", key), t.index))


def is_tunings_sweep(factors: Sequence[str], base_wbc: Mapping[str, Any] | None) -> bool:
    """Whether a sweep varies ``wbc.*`` settings of the ``paper`` profile (and not the
    profile itself)."""
    return (
        base_wbc is not None
        and base_wbc.get("profile") == "paper"
        and "controller" not in factors
        and any(is_wbc_factor(f) for f in factors)
    )


def tuning_wbc_table(base_wbc: Mapping[str, Any], factors: Mapping[str, Any]) -> dict[str, Any]:
    """The ``[wbc]`` table of a tuning: the base's, with the tuning's ``wbc.*`` values."""
    table = dict(base_wbc)
    for name, value in factors.items():
        if is_wbc_factor(name):
            table = with_wbc_setting(table, name, float(value))
    return table


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, int | float):
        return repr(float(value)) if isinstance(value, float) else str(value)
    raise ValueError(f"cannot write {value!r} to TOML: expected a number, a string or a bool")


def toml_tables(name: str, table: Mapping[str, Any]) -> str:
    """``table`` as TOML under ``[name]``, its sub-tables as ``[name.sub]`` (keys sorted
    within each table; a table of sub-tables only has no header of its own)."""
    values = [
        f"{k} = {_toml_value(v)}" for k, v in sorted(table.items()) if not isinstance(v, Mapping)
    ]
    blocks = ["\n".join([f"[{name}]", *values]) + "\n"] if values or not table else []
    blocks += [
        toml_tables(f"{name}.{k}", v) for k, v in sorted(table.items()) if isinstance(v, Mapping)
    ]
    return "\n".join(blocks)


def best_tuning_toml(tuning: Tuning, base_wbc: Mapping[str, Any], sweep_name: str) -> str:
    """A jump config file holding the best tuning's ``[wbc]`` table (for ``armswing jump
    --config`` and ``armswing compare --config``), with a header saying where it is from."""
    key = "stabilization_time_sagittal_s"
    other = sorted(f for f in tuning.factors if not is_wbc_factor(f))
    header = [
        f"# The best tuning of the paper profile found by the sweep '{sweep_name}' "
        f"(sample {tuning.index}).",
        "# Criterion, stated before the study ran: " + BEST_TUNING_CRITERION + ".",
        f"# NAS sagittal stabilization time {tuning.mean('NAS', key):.4g} s, AS "
        f"{tuning.mean('AS', key):.4g} s (means over {len(tuning.nas_rows)} seed(s)).",
        "#   armswing jump --config THIS_FILE --scenario NAS",
        "#   armswing compare --config THIS_FILE",
    ]
    if other:
        header.append(
            "# Not in this file (the sweep's other factors): "
            + ", ".join(f"{f} = {tuning.factors[f]}" for f in other)
        )
    return (
        "\n".join(header) + "\n\n" + toml_tables("wbc", tuning_wbc_table(base_wbc, tuning.factors))
    )


__all__ = [
    "AT_REST",
    "BEST_TUNING_CRITERION",
    "CLAIMS",
    "LANDED",
    "OUTCOMES",
    "Claim",
    "ClaimSummary",
    "Distribution",
    "Fractions",
    "Importance",
    "Tuning",
    "best_tuning",
    "best_tuning_toml",
    "binned_rates",
    "claim_summaries",
    "distribution",
    "group_tunings",
    "importance",
    "is_tunings_sweep",
    "outcome_fractions",
    "relative_change",
    "seed_mean",
    "toml_tables",
    "tuning_wbc_table",
]
