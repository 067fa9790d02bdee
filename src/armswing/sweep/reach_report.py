"""The section "What can arm swing do?" of a ``[sweep] reach`` sweep's report.

One row per combination of the factors (the case, the planner, ...) with both an AS and a
NAS cell of the same seed: the highest jump the planner plans AS and NAS and their ratio,
the simulated jump's apex AS and NAS, and the AS - NAS difference of its take-off budget
(:mod:`armswing.evaluation.takeoff`): take-off height, the height bought by the speed, the
push-off's work of the legs and trunk and of the arms, and the arms' share of the vertical
momentum, then the joint work over the whole jump, legs and trunk against arms.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from armswing.evaluation import report_kit as kit

Row = Mapping[str, Any]

COLUMNS: tuple[tuple[str, str], ...] = (
    ("planned_highest_jump_m", "planned highest jump [m]"),
    ("reached_height_m", "simulated apex [m]"),
    ("takeoff_takeoff_height_m", "take-off height [m]"),
    ("takeoff_speed_height_m", "vz^2/2g [m]"),
    ("takeoff_work_legs_trunk_j", "push-off work, legs+trunk [J]"),
    ("takeoff_work_arms_j", "push-off work, arms [J]"),
    ("takeoff_arms_momentum_share_z", "arms' share of vertical momentum"),
    ("energy_legs_trunk_j", "jump joint work, legs+trunk [J]"),
    ("energy_arms_j", "jump joint work, arms [J]"),
)


def _number(value: Any) -> float:
    return float(value) if isinstance(value, int | float) and value is not None else math.nan


def reach_pairs(rows: Sequence[Row], factors: Sequence[str]) -> list[dict[str, Any]]:
    """Each factor combination and seed with an AS and a NAS row: the factors, and per
    :data:`COLUMNS` metric its AS and NAS values (nan where the run did not give it)."""
    by_key: dict[tuple[Any, ...], dict[str, Row]] = {}
    for r in rows:
        key = (*(r.get(f) for f in factors), r.get("seed"))
        by_key.setdefault(key, {})[str(r["scenario"])] = r
    out = []
    for key, pair in by_key.items():
        if "AS" not in pair or "NAS" not in pair:
            continue
        entry: dict[str, Any] = dict(zip([*factors, "seed"], key, strict=True))
        entry["status"] = {s: pair[s]["status"] for s in ("AS", "NAS")}
        for metric, _ in COLUMNS:
            entry[metric] = {s: _number(pair[s].get(metric)) for s in ("AS", "NAS")}
        out.append(entry)
    return out


def _ratio(a: float, b: float) -> float:
    return a / b if math.isfinite(a) and math.isfinite(b) and b != 0 else math.nan


def reach_section(rows: Sequence[Row], factors: Sequence[str]) -> str | None:
    """The section's HTML, or None if the sweep's rows have no reach columns."""
    if not rows or "planned_highest_jump_m" not in rows[0]:
        return None
    pairs = reach_pairs(rows, factors)
    head: list[str] = [*factors]
    head += ["planned AS [m]", "planned NAS [m]", "AS / NAS"]
    head += ["status AS / NAS", "apex AS [m]", "apex NAS [m]"]
    head += [f"AS - NAS: {label}" for metric, label in COLUMNS[2:]]
    cells = []
    for p in pairs:
        planned = p["planned_highest_jump_m"]
        reached = p["reached_height_m"]
        line: list[Any] = [str(p[f]) for f in factors]
        line += [planned["AS"], planned["NAS"], _ratio(planned["AS"], planned["NAS"])]
        line += [f"{p['status']['AS']} / {p['status']['NAS']}", reached["AS"], reached["NAS"]]
        line += [p[m]["AS"] - p[m]["NAS"] for m, _ in COLUMNS[2:]]
        cells.append(line)
    table = kit.table_html(
        head,
        cells,
        caption="What can arm swing do? The highest planned jump and the simulated jump's "
        "take-off budget, AS against NAS",
        table_id="reach",
        notes=(
            "planned: the highest jump the row's planner plans for its robot at its distance "
            "(CoM apex above standing). apex: the simulated jump's. AS - NAS: the take-off "
            "budget over the push-off (take-off height + vz^2/2g = apex; kinetic energy = "
            "joints' work + gravity's + the rest) and the joint work |tau qd| over the jump.",
        ),
    )
    return str(kit.join([kit.heading(2, "What can arm swing do?", "reach"), table]))


__all__ = ["COLUMNS", "reach_pairs", "reach_section"]
