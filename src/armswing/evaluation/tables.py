"""Tables I (HDMA), II (TLSE) and III (stabilization time) in the paper's layout.

Each table has the paper's rows, our values and the paper's values in extra columns,
and can be written as Markdown, CSV or HTML. Values that could not be computed are
written ``n/a`` (Markdown, HTML) or left empty (CSV), with the reason below the table.
"""

from __future__ import annotations

import csv
import html
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

from armswing.evaluation import paper
from armswing.evaluation.summary import ScenarioMetrics, failure_label

Cell = float | str


@dataclass(frozen=True)
class Table:
    """A small table.

    Attributes:
        key: File stem (``table1_hdma``).
        title: The paper's caption, with what we add.
        columns: Column headers (units in brackets).
        rows: Rows of cells: text, or numbers formatted with ``digits`` significant digits.
        notes: Lines printed under the table (reasons for ``n/a``, definitions).
        digits: Significant digits of numbers in Markdown and HTML.
    """

    key: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    notes: tuple[str, ...] = field(default=())
    digits: int = 4

    def _text(self, cell: Cell) -> str:
        if isinstance(cell, str):
            return cell
        if not math.isfinite(cell):
            return "n/a"
        return f"{cell:.{self.digits}g}"

    def markdown(self) -> str:
        lines = [f"**{self.title}**", ""]
        lines.append("| " + " | ".join(self.columns) + " |")
        lines.append("|" + "|".join("---" for _ in self.columns) + "|")
        for row in self.rows:
            lines.append("| " + " | ".join(self._text(c) for c in row) + " |")
        if self.notes:
            lines.append("")
            lines.extend(f"- {note}" for note in self.notes)
        return "\n".join(lines) + "\n"

    def csv(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.columns)
        for row in self.rows:
            writer.writerow(
                c if isinstance(c, str) else (f"{c:.10g}" if math.isfinite(c) else "") for c in row
            )
        return buffer.getvalue()

    def html(self) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(self._text(c))}</td>" for c in row) + "</tr>"
            for row in self.rows
        )
        notes = "".join(f"<li>{html.escape(n)}</li>" for n in self.notes)
        notes_html = f'<ul class="notes">{notes}</ul>' if notes else ""
        return (
            f'<table id="{self.key}"><caption>{html.escape(self.title)}</caption>'
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{notes_html}"
        )


def _reasons(results: Mapping[str, ScenarioMetrics], keys: Sequence[str]) -> tuple[str, ...]:
    notes = []
    for scenario, result in results.items():
        for key in keys:
            if key in result.reasons:
                notes.append(f"{scenario} {key}: {result.reasons[key]}")
    return tuple(notes)


def table_1_hdma(results: Mapping[str, ScenarioMetrics]) -> Table:
    """Table I: HDMA (eq. 37) per scenario, ours and the paper's."""
    rows: tuple[tuple[Cell, ...], ...] = tuple(
        (s, r.get("hdma_m_per_s"), paper.PAPER_HDMA_M_PER_S.get(r.scenario, math.nan))
        for s, r in results.items()
    )
    return Table(
        key="table1_hdma",
        title="TABLE I. HDMA (eq. 37)",
        columns=("Scenario", "HDMA, ours [m/s]", "HDMA, paper [m/s]"),
        rows=rows,
        notes=(
            "HDMA = sqrt(h^2 + d^2) / (t_stance + t_flight); h: CoM apex above standing, "
            "d: CoM x from start to rest.",
            *_reasons(results, ("hdma_m_per_s", "distance_m")),
        ),
    )


def table_1a_agility_inputs(results: Mapping[str, ScenarioMetrics]) -> Table:
    """The quantities behind Table I, and Haldane's vertical jumping agility."""
    keys = (
        ("reached_height_m", "h [m]"),
        ("distance_m", "d [m]"),
        ("stance_duration_s", "t_stance [s]"),
        ("flight_duration_s", "t_flight [s]"),
        ("apogee_duration_s", "t_apogee [s]"),
        ("vertical_agility_m_per_s", "h / (t_stance + t_apogee) [m/s]"),
        ("takeoff_vx_m_per_s", "take-off vx [m/s]"),
        ("plan_takeoff_vx_m_per_s", "planned vx [m/s]"),
        ("takeoff_vz_m_per_s", "take-off vz [m/s]"),
        ("plan_takeoff_vz_m_per_s", "planned vz [m/s]"),
    )
    rows: tuple[tuple[Cell, ...], ...] = tuple(
        (s, *(r.get(k) for k, _ in keys)) for s, r in results.items()
    )
    return Table(
        key="table1a_agility_inputs",
        title="TABLE I-a. The jump behind Table I (not in the paper)",
        columns=("Scenario", *(label for _, label in keys)),
        rows=rows,
        notes=_reasons(results, tuple(k for k, _ in keys)),
    )


_TLSE_ROWS = (
    ("vx", "vx", "m/s", "m"),
    ("vz", "vz", "m/s", "m"),
    ("pitch", "pitch moment", "N·m·s", "N·m·s²"),
)
_TLSE_KEYS = {
    "vx": ("tlse_vx_sum_m_per_s", "tlse_vx_integral_m"),
    "vz": ("tlse_vz_sum_m_per_s", "tlse_vz_integral_m"),
    "pitch": ("tlse_pitch_sum_n_m_s", "tlse_pitch_integral_n_m_s2"),
}


def table_2_tlse(results: Mapping[str, ScenarioMetrics]) -> Table:
    """Table II: TLSE of vx, vz and the pitch moment, as a sum (paper's units) and integral."""
    scenarios = tuple(results)
    rows: list[tuple[Cell, ...]] = []
    for name, label, sum_unit, int_unit in _TLSE_ROWS:
        k_sum, k_int = _TLSE_KEYS[name]
        rows.append(
            (
                label,
                sum_unit,
                *(results[s].get(k_sum) for s in scenarios),
                *(paper.PAPER_TLSE[name].get(results[s].scenario, math.nan) for s in scenarios),
                int_unit,
                *(results[s].get(k_int) for s in scenarios),
            )
        )
    columns = (
        "Quantity",
        "unit of sum",
        *(f"{s}, ours (sum)" for s in scenarios),
        *(f"{s}, paper" for s in scenarios),
        "unit of integral",
        *(f"{s}, ours (integral)" for s in scenarios),
    )
    return Table(
        key="table2_tlse",
        title="TABLE II. TLSE (total landing steady-state error)",
        columns=columns,
        rows=tuple(rows),
        notes=(
            "sum: sum of |s - 0| over the log's samples (1 kHz for a jump run) from touch-down "
            "to rest (the paper's units); integral: the time integral of |s| over the same "
            "window.",
            *_reasons(results, tuple(k for pair in _TLSE_KEYS.values() for k in pair)),
        ),
    )


def table_3_stabilization(results: Mapping[str, ScenarioMetrics]) -> Table:
    """Table III: stabilization time per scenario, ours by the paper's definition (vx, vz
    and pitch moment at rest, and each of them) beside the paper's, and ours with every axis
    at rest (also vy, roll and yaw: the run's rest)."""
    rows: tuple[tuple[Cell, ...], ...] = tuple(
        (
            s,
            r.get("stabilization_time_sagittal_s"),
            paper.PAPER_STABILIZATION_TIME_S.get(r.scenario, math.nan),
            r.get("stabilization_time_vx_s"),
            r.get("stabilization_time_vz_s"),
            r.get("stabilization_time_pitch_s"),
            r.get("stabilization_time_s"),
        )
        for s, r in results.items()
    )
    return Table(
        key="table3_stabilization_time",
        title="TABLE III. Stabilization time (from touch-down)",
        columns=(
            "Scenario",
            "ours [s]",
            "paper [s]",
            "vx at rest [s]",
            "vz at rest [s]",
            "pitch moment at rest [s]",
            "every axis at rest [s]",
        ),
        rows=rows,
        notes=_reasons(results, ("stabilization_time_sagittal_s", "stabilization_time_s")),
    )


def labelled(results: Mapping[str, ScenarioMetrics]) -> dict[str, ScenarioMetrics]:
    """The results keyed by a row label that marks a failed run: ``"NAS (fell)"``,
    ``"AS (not at rest)"``, ``"NAS (off target)"``."""
    out = {}
    for s, r in results.items():
        label = failure_label(r)
        if label is not None:
            s = f"{s} ({label})"
        out[s] = r
    return out


def all_tables(results: Mapping[str, ScenarioMetrics], profile: str = "") -> tuple[Table, ...]:
    """Tables I, I-a, II and III; a failed run's rows are marked; ``profile`` names them."""
    results = labelled(results)
    tables = (
        table_1_hdma(results),
        table_1a_agility_inputs(results),
        table_2_tlse(results),
        table_3_stabilization(results),
    )
    if not profile:
        return tables
    return tuple(
        replace(t, key=f"{t.key}_{profile}", title=f"{t.title} [controller: {profile}]")
        for t in tables
    )


def tables_markdown(tables: Sequence[Table]) -> str:
    """All tables as one Markdown document (``tables.md``)."""
    return "# Tables I-III: ours beside the paper's\n\n" + "\n".join(t.markdown() for t in tables)
