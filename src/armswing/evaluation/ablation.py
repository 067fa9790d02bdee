"""What each extra task of the ``armswing`` profile does: the table of its switches.

Each row is the ``armswing`` profile with one switch flipped, AS and NAS run again, and
its AS-vs-NAS change of each key metric beside the profile's own. A switch can flip and
change nothing: a bound that never engages leaves the runs as they were. Such a row says
so (:func:`inactive_note`): where the switch has a count of the ticks it acted
(:data:`ACTIVITY_COUNTS`, in run.json's ``result``) and that count is 0 in every run
where the switch was on, and where the flipped runs give every metric exactly as the
profile's own runs do.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from armswing.evaluation.metrics import relative_change
from armswing.evaluation.summary import ScenarioMetrics, fell
from armswing.evaluation.tables import Table

ABLATION_KEYS: tuple[tuple[str, str, str], ...] = (
    ("hdma_m_per_s", "HDMA, AS vs NAS", "relative"),
    ("stabilization_time_s", "stabilization time, AS - NAS [s]", "difference"),
    ("peak_grf_landing_per_weight", "peak landing force, AS - NAS [body weights]", "difference"),
    ("energy_total_j", "joint work, AS vs NAS", "relative"),
)
"""The key metrics of the per-extra-task table: a relative change, or a difference (for
times that can be near zero, where a ratio says little)."""

ACTIVITY_COUNTS: dict[str, tuple[str, str]] = {
    "push_off_torso_bound": ("torso_bound_ticks", "the bound never engages"),
}
"""Per switch: the count in run.json's ``result`` of the ticks it acted, and what a count
of 0 means."""

Activity = Mapping[str, Mapping[str, object]]
"""``{scenario: run.json result}`` of a pair of runs."""


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %" if math.isfinite(x) else "n/a"


def same_metrics(a: Mapping[str, ScenarioMetrics], b: Mapping[str, ScenarioMetrics]) -> bool:
    """Whether two AS/NAS pairs give every scalar metric exactly alike (nan alike too)."""
    for scenario in ("AS", "NAS"):
        x, y = a[scenario].values, b[scenario].values
        if x.keys() != y.keys():
            return False
        for key, value in x.items():
            other = y[key]
            if isinstance(value, dict) or isinstance(other, dict):
                if value != other:
                    return False
            elif not (value == other or (value != value and other != other)):
                return False
    return True


def inactive_note(
    switch: str,
    base: Mapping[str, ScenarioMetrics],
    flipped: Mapping[str, ScenarioMetrics],
    switched_on: Activity | None,
) -> str:
    """What the row of ``switch`` says when the switch never acts (empty: it acts).

    Args:
        switch: The switch's name.
        base: The profile's own pair; ``flipped``: the pair with the switch flipped.
        switched_on: run.json ``result`` of the pair in which the switch was on (the
            base's or the flipped one's), for its :data:`ACTIVITY_COUNTS` count.
    """
    parts = []
    counted = ACTIVITY_COUNTS.get(switch)
    if counted is not None and switched_on:
        key, meaning = counted
        counts = [switched_on.get(s, {}).get(key) for s in ("AS", "NAS")]
        if all(isinstance(c, int) and c == 0 for c in counts):
            parts.append(f"never acts: {meaning} ({key} 0 in AS and NAS)")
    if same_metrics(base, flipped):
        parts.append("every metric as with the profile as is")
    if parts and not parts[0].startswith("never acts"):
        parts[0] = "no effect: " + parts[0]
    return "; ".join(parts)


def ablation_table(
    base: Mapping[str, ScenarioMetrics],
    ablation: Mapping[str, Mapping[str, ScenarioMetrics]],
    switches: Mapping[str, bool],
    activity: Mapping[str, Activity] | None = None,
) -> Table:
    """What each extra task of the ``armswing`` profile does to the AS-vs-NAS difference.

    One row per switch: the ``armswing`` profile with that one switch flipped, its AS-vs-NAS
    change of each key metric beside the profile's own (``base``); a failed run is named;
    the last column says when the switch never acts (:func:`inactive_note`).

    Args:
        activity: ``{"": base results, switch: flipped results}`` of run.json ``result``
            per scenario (the tick counts of :data:`ACTIVITY_COUNTS`); None: not known.
    """

    def change(results: Mapping[str, ScenarioMetrics], key: str, kind: str) -> str:
        failed = [s for s, r in results.items() if fell(r)]
        if failed:
            return f"{', '.join(failed)} failed"
        a, b = results["AS"].get(key), results["NAS"].get(key)
        if kind == "difference":
            return f"{a - b:+.3f}" if math.isfinite(a - b) else "n/a"
        return _pct(relative_change(a, b))

    activity = activity or {}
    rows: list[tuple[str, ...]] = [
        ("armswing profile as is", "-", *(change(base, k, c) for k, _, c in ABLATION_KEYS), "")
    ]
    for name, results in ablation.items():
        was_on = switches.get(name, False)
        was, now = ("on", "off") if was_on else ("off", "on")
        note = inactive_note(name, base, results, activity.get("" if was_on else name))
        rows.append(
            (name, f"{was} -> {now}", *(change(results, k, c) for k, _, c in ABLATION_KEYS), note)
        )
    return Table(
        key="ablation",
        title="What each extra task does: AS vs NAS with one switch of the armswing profile flipped",
        columns=("Switch", "Flipped", *(label for _, label, _ in ABLATION_KEYS), "Note"),
        rows=tuple(rows),
        notes=(
            "Each row: the armswing profile with only that switch flipped, AS and NAS run again.",
            "Note: 'never acts' where the switch's own count of the ticks it acted is 0 in "
            "the runs where it was on; 'every metric as with the profile as is' where the "
            "flipped runs change nothing.",
        ),
    )


__all__ = ["ABLATION_KEYS", "ACTIVITY_COUNTS", "ablation_table", "inactive_note", "same_metrics"]
