"""Effect maps of a sweep: where arm swing helps, by how much, and how surely.

From a sweep's rows (:mod:`armswing.sweep.engine`), for each metric:

- **AS minus NAS** (:func:`paired_differences`): each AS cell is paired with the NAS cell
  that has the same factor values and seed; a pair counts only if both jumps are ``ok``.
- **Effect map** over two factors (:func:`effect_map`): the mean difference in each cell
  of the two factors' levels, pooled over the other factors and the seeds; a cell where
  the pooled differences do not all have the same sign is marked (hatched, and ``mixed``
  in the data).
- **Success-rate map**: the fraction of ``ok`` jumps per scenario over two factors.
- **One-factor lines**: per scenario, the metric's mean and spread (standard deviation)
  over each level of one factor.

A numeric factor with more than :data:`MAX_LEVELS` distinct values (a Latin-hypercube
sweep) is cut into :data:`LHS_BINS` equal bins, labelled by their centres. Pure functions
of the rows; :func:`write_sweep_report` draws the figures (PNG and SVG) and
``report.html`` (the report kit's page, :mod:`armswing.evaluation.report_kit`), which
opens with its answer: the overall AS-minus-NAS table (:func:`summary_table`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from armswing.evaluation import report_kit as kit
from armswing.evaluation.figures import PAPER_STYLE, PNG_DPI, SCENARIO_COLORS
from armswing.evaluation.intervals import METHOD, PAIRING
from armswing.sweep.pairs import Row, paired_differences
from armswing.sweep.seed_intervals import combinations_html, has_seeds

MAX_LEVELS = 8
LHS_BINS = 5
MAX_PAIR_FACTORS = 6
"""Maps over every pair of factors are drawn for at most this many factors (a tuning
sweep's 15 factors would give 105 maps per figure)."""
MAIN_METRICS: tuple[tuple[str, str, bool], ...] = (
    # (metric, label, whether larger is better)
    ("hdma_m_per_s", "HDMA [m/s]", True),
    ("reached_height_m", "reached height [m]", True),
    ("stabilization_time_s", "stabilization time [s]", False),
    ("energy_total_j", "joint work, push-off to rest [J]", False),
    ("settling_time_past_plan_s", "settling past the plan [s]", False),
    ("peak_grf_landing_per_weight", "peak landing force [body weights]", False),
)
"""The metrics mapped by default, with their axis label and sense."""


@dataclass(frozen=True)
class Levels:
    """The levels of one factor: labels, and the level index of each row (-1: none)."""

    factor: str
    labels: tuple[str, ...]
    index: np.ndarray


def factor_levels(rows: Sequence[Row], factor: str) -> Levels:
    """A factor's levels over ``rows`` (binned when it has more than MAX_LEVELS values)."""
    values = [r.get(factor) for r in rows]
    distinct = sorted({v for v in values if v is not None}, key=lambda v: (str(type(v)), v))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in distinct)
    if numeric and len(distinct) > MAX_LEVELS:
        low, high = float(min(distinct)), float(max(distinct))
        edges = np.linspace(low, high, LHS_BINS + 1)
        index = np.array(
            [
                -1
                if v is None
                else min(int(np.searchsorted(edges, v, side="right")) - 1, LHS_BINS - 1)
                for v in values
            ]
        )
        centres = 0.5 * (edges[:-1] + edges[1:])
        return Levels(factor, tuple(f"{c:.3g}" for c in centres), index)
    lookup = {v: k for k, v in enumerate(distinct)}
    labels = tuple(f"{v:g}" if numeric else str(v) for v in distinct)
    return Levels(factor, labels, np.array([lookup.get(v, -1) for v in values]))


@dataclass(frozen=True)
class EffectMap:
    """A metric's AS-minus-NAS mean over two factors' levels.

    Attributes:
        mean: (len(y levels), len(x levels)) mean difference; nan where no pair.
        count: Number of pairs pooled in each cell.
        mixed: True where the pooled differences do not share one sign.
    """

    metric: str
    x: Levels
    y: Levels
    mean: np.ndarray
    count: np.ndarray
    mixed: np.ndarray


def effect_map(
    rows: Sequence[Row], factors: Sequence[str], metric: str, x: str, y: str
) -> EffectMap:
    """The AS-minus-NAS map of ``metric`` over factors ``x`` and ``y`` (module docstring)."""
    as_rows = [r for r in rows if r["scenario"] == "AS"]
    xl, yl = factor_levels(as_rows, x), factor_levels(as_rows, y)
    level_of = {
        r["cell_index"]: (int(i), int(j))
        for r, i, j in zip(as_rows, yl.index, xl.index, strict=True)
    }
    shape = (len(yl.labels), len(xl.labels))
    sums, count = np.zeros(shape), np.zeros(shape, dtype=int)
    positive, negative = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool)
    for r, d in paired_differences(rows, factors, metric):
        i, j = level_of[r["cell_index"]]
        if i < 0 or j < 0:
            continue
        sums[i, j] += d
        count[i, j] += 1
        positive[i, j] |= d > 0
        negative[i, j] |= d < 0
    mean = np.full(shape, np.nan)
    np.divide(sums, count, out=mean, where=count > 0)
    return EffectMap(metric, xl, yl, mean, count, positive & negative)


def success_rate(
    rows: Sequence[Row], scenario: str, x: str, y: str
) -> tuple[Levels, Levels, np.ndarray]:
    """Fraction of ``ok`` jumps of ``scenario`` over the levels of ``x`` and ``y``."""
    sub = [r for r in rows if r["scenario"] == scenario]
    xl, yl = factor_levels(sub, x), factor_levels(sub, y)
    ok = np.zeros((len(yl.labels), len(xl.labels)))
    total = np.zeros_like(ok)
    for r, i, j in zip(sub, yl.index, xl.index, strict=True):
        if i >= 0 and j >= 0:
            total[i, j] += 1
            ok[i, j] += r["status"] == "ok"
    with np.errstate(invalid="ignore", divide="ignore"):
        return xl, yl, np.where(total > 0, ok / np.maximum(total, 1), np.nan)


def one_factor_lines(
    rows: Sequence[Row], factor: str, metric: str
) -> dict[str, tuple[Levels, np.ndarray, np.ndarray, np.ndarray]]:
    """Per scenario: (levels, mean, standard deviation, count) of the ``ok`` rows' metric."""
    out = {}
    for scenario in ("AS", "NAS"):
        sub = [
            r
            for r in rows
            if r["scenario"] == scenario
            and r["status"] == "ok"
            and r.get(metric) is not None
            and math.isfinite(r[metric])
        ]
        if not sub:
            continue
        levels = factor_levels(sub, factor)
        n = len(levels.labels)
        mean, std, count = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, dtype=int)
        for k in range(n):
            values = np.array([r[metric] for r, i in zip(sub, levels.index, strict=True) if i == k])
            if values.size:
                mean[k], std[k], count[k] = values.mean(), values.std(), values.size
        out[scenario] = (levels, mean, std, count)
    return out


# ----------------------------------------------------------------------- drawing
def _save(fig: Figure, out_dir: Path, stem: str) -> tuple[Path, Path]:
    png, svg = out_dir / f"{stem}.png", out_dir / f"{stem}.svg"
    fig.savefig(png, dpi=PNG_DPI // 2, metadata={"Software": None})
    fig.savefig(svg, metadata={"Date": None, "Creator": None})
    return png, svg


def _pairs(factors: Sequence[str]) -> list[tuple[str, str]]:
    if len(factors) > MAX_PAIR_FACTORS:
        return []
    return [
        (factors[i], factors[j]) for i in range(len(factors)) for j in range(i + 1, len(factors))
    ]


def _short(name: str) -> str:
    return name.removeprefix("perturbation.").replace("_", " ")


def draw_effect_maps(
    rows: Sequence[Row], factors: Sequence[str], metric: str, label: str, out_dir: Path
) -> tuple[Path, Path] | None:
    """One figure: the AS-minus-NAS map of ``metric`` for every pair of factors."""
    pairs = _pairs(factors)
    if not pairs:
        return None
    maps = [effect_map(rows, factors, metric, x, y) for x, y in pairs]
    if all(np.isnan(e.mean).all() for e in maps):
        return None
    columns = min(3, len(maps))
    lines = math.ceil(len(maps) / columns)
    fig = Figure(figsize=(2.6 * columns, 2.3 * lines), layout="constrained")
    limit = max(float(np.nanmax(np.abs(e.mean))) for e in maps if not np.isnan(e.mean).all())
    limit = limit if limit > 0 else 1.0
    image = None
    for k, e in enumerate(maps):
        ax = fig.add_subplot(lines, columns, k + 1)
        image = ax.imshow(
            e.mean, cmap="RdBu_r", vmin=-limit, vmax=limit, origin="lower", aspect="auto"
        )
        for i in range(e.mean.shape[0]):
            for j in range(e.mean.shape[1]):
                if np.isnan(e.mean[i, j]):
                    ax.text(j, i, "n/a", ha="center", va="center", fontsize=5, color="0.4")
                    continue
                text = f"{e.mean[i, j]:.3g}" + (" ~" if e.mixed[i, j] else "")
                dark = abs(e.mean[i, j]) > 0.6 * limit
                ax.text(
                    j, i, text, ha="center", va="center", fontsize=5, color="w" if dark else "k"
                )
                if e.mixed[i, j]:
                    ax.add_patch(
                        mpl.patches.Rectangle(
                            (j - 0.5, i - 0.5),
                            1,
                            1,
                            fill=False,
                            hatch="///",
                            edgecolor="0.5",
                            linewidth=0,
                        )
                    )
        ax.set_xticks(range(len(e.x.labels)), e.x.labels)
        ax.set_yticks(range(len(e.y.labels)), e.y.labels)
        ax.set_xlabel(_short(e.x.factor))
        ax.set_ylabel(_short(e.y.factor))
    if image is not None:
        fig.colorbar(image, ax=fig.axes, shrink=0.8, label=f"AS $-$ NAS: {label}")
    return _save(fig, out_dir, f"effect_{metric}")


def draw_success_maps(
    rows: Sequence[Row], factors: Sequence[str], out_dir: Path
) -> tuple[Path, Path] | None:
    """The fraction of jumps that worked, per scenario, for every pair of factors."""
    pairs = _pairs(factors)
    if not pairs:
        return None
    fig = Figure(figsize=(2.4 * len(pairs), 4.4), layout="constrained")
    image = None
    for row_k, scenario in enumerate(("AS", "NAS")):
        for k, (x, y) in enumerate(pairs):
            ax = fig.add_subplot(2, len(pairs), row_k * len(pairs) + k + 1)
            xl, yl, rate = success_rate(rows, scenario, x, y)
            image = ax.imshow(
                rate, cmap="Greens", vmin=0.0, vmax=1.0, origin="lower", aspect="auto"
            )
            for i in range(rate.shape[0]):
                for j in range(rate.shape[1]):
                    if not np.isnan(rate[i, j]):
                        ax.text(j, i, f"{rate[i, j]:.0%}", ha="center", va="center", fontsize=5)
            ax.set_xticks(range(len(xl.labels)), xl.labels)
            ax.set_yticks(range(len(yl.labels)), yl.labels)
            ax.set_xlabel(_short(x))
            ax.set_ylabel(_short(y))
            ax.set_title(scenario, color=SCENARIO_COLORS[scenario])
    if image is not None:
        fig.colorbar(image, ax=fig.axes, shrink=0.8, label="jumps that worked")
    return _save(fig, out_dir, "success_rate")


def draw_one_factor_lines(
    rows: Sequence[Row], factors: Sequence[str], metric: str, label: str, out_dir: Path
) -> tuple[Path, Path] | None:
    """Per factor, the metric's mean (line) and standard deviation (band) for AS and NAS."""
    fig = Figure(figsize=(2.3 * len(factors), 2.2), layout="constrained")
    drawn = False
    for k, factor in enumerate(factors):
        ax = fig.add_subplot(1, len(factors), k + 1)
        for scenario, (levels, mean, std, _) in one_factor_lines(rows, factor, metric).items():
            x = np.arange(len(levels.labels))
            color = SCENARIO_COLORS[scenario]
            ax.plot(x, mean, marker="o", markersize=2.5, color=color, label=scenario)
            ax.fill_between(x, mean - std, mean + std, color=color, alpha=0.2, linewidth=0)
            ax.set_xticks(x, levels.labels)
            drawn = True
        ax.set_xlabel(_short(factor))
        if k == 0:
            ax.set_ylabel(label)
            if ax.lines:
                ax.legend()
    if not drawn:
        return None
    return _save(fig, out_dir, f"lines_{metric}")


# ------------------------------------------------------------------------ report
@dataclass(frozen=True)
class ReportFigure:
    caption: str
    png: Path
    svg: Path


def effect_summary(rows: Sequence[Row], factors: Sequence[str]) -> list[dict[str, Any]]:
    """Per main metric: pairs, mean AS-minus-NAS, and how often AS is better."""
    out = []
    for metric, label, larger_better in MAIN_METRICS:
        diffs = np.array([d for _, d in paired_differences(rows, factors, metric)])
        if diffs.size == 0:
            out.append({"metric": metric, "label": label, "pairs": 0})
            continue
        better = (diffs > 0) if larger_better else (diffs < 0)
        out.append(
            {
                "metric": metric,
                "label": label,
                "pairs": int(diffs.size),
                "mean_difference": float(diffs.mean()),
                "as_better_fraction": float(better.mean()),
            }
        )
    return out


def summary_table(rows: Sequence[Row], factors: Sequence[str]) -> kit.Markup:
    """The report's answer: per main metric, the pairs, the mean AS - NAS, which way is
    better, and in how many pairs AS is better."""
    senses = {metric: larger for metric, _, larger in MAIN_METRICS}
    cells = [
        (
            s["label"],
            "higher" if senses[s["metric"]] else "lower",
            str(s["pairs"]),
            *(
                (f"{s['mean_difference']:+.4g}", f"{s['as_better_fraction']:.0%}")
                if s["pairs"]
                else ("n/a", "n/a")
            ),
        )
        for s in effect_summary(rows, factors)
    ]
    return kit.table_html(
        ("metric", "better is", "pairs", "mean AS - NAS", "AS better in"),
        cells,
        caption="Where arm swing helps: AS minus NAS over every pair of the sweep",
        table_id="answer",
        answer=True,
    )


def sweep_report_html(
    name: str,
    rows: Sequence[Row],
    factors: Sequence[str],
    total_cells: int,
    figures: Sequence[ReportFigure],
    base_dir: Path,
    sections: Sequence[str] = (),
) -> str:
    """The report page (figures linked relative to ``base_dir``), opening with its answer
    (:func:`summary_table`); ``sections``: HTML of further sections, placed before the
    figures."""
    statuses: dict[str, int] = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    status_text = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    answer = kit.join(
        [
            summary_table(rows, factors),
            kit.paragraph(
                kit.Markup("{} of {} cells done ({}). Factors: {}.").format(
                    len(rows),
                    total_cells,
                    status_text,
                    kit.Markup(", ").join(kit.Markup("<code>{}</code>").format(f) for f in factors),
                )
            ),
            kit.paragraph(
                "AS minus NAS pairs an AS jump with the NAS jump of the same factors and seed; "
                "a pair counts only when both jumps worked. Maps pool the other factors and the "
                "seeds; a hatched cell (~) is one where the pooled differences do not all have "
                "the same sign.",
                "note",
            ),
        ]
    )
    parts: list[kit.Section] = []
    if has_seeds(rows, factors):
        parts.append(
            kit.Section(
                "Over the seeds, per factor combination",
                kit.join(
                    [
                        kit.paragraph(
                            f"AS - NAS of the cells that differ only by their seed: median "
                            f"[95 % interval] ({METHOD}; {PAIRING}); \u201cno clear "
                            "difference\u201d where the interval holds 0."
                        ),
                        kit.Markup(
                            combinations_html(rows, factors, [m for m, _, _ in MAIN_METRICS])
                        ),
                    ]
                ),
            )
        )
    parts += [kit.Section("", kit.Markup(section)) for section in sections]
    figure_parts: list[str | kit.Markup] = []
    if len(factors) > MAX_PAIR_FACTORS:
        figure_parts.append(
            kit.paragraph(
                f"{len(factors)} factors: the maps over pairs of factors are drawn for at most "
                f"{MAX_PAIR_FACTORS}; the one-factor lines are below."
            )
        )
    figure_parts += [
        kit.figure_html(
            f.png.relative_to(base_dir).as_posix(),
            f.caption,
            link=f.svg.relative_to(base_dir).as_posix(),
            wide=True,
        )
        for f in figures
    ]
    parts.append(kit.Section("Figures", kit.join(figure_parts)))
    return kit.render_page(
        title=f"armswing sweep: {name}",
        heading=f"Sweep {name}: when does arm swing help?",
        answer_heading="Overall",
        answer=answer,
        sections=parts,
    )


def draw_report_figures(
    rows: Sequence[Row], factors: Sequence[str], figures_dir: Path
) -> list[ReportFigure]:
    """Every figure of the report, into ``figures_dir``."""
    figures_dir.mkdir(parents=True, exist_ok=True)
    out: list[ReportFigure] = []
    with mpl.rc_context(PAPER_STYLE):
        for metric, label, _ in MAIN_METRICS:
            drawn = draw_effect_maps(rows, factors, metric, label, figures_dir)
            if drawn is not None:
                out.append(
                    ReportFigure(f"AS minus NAS: {label}, over each pair of factors", *drawn)
                )
        drawn = draw_success_maps(rows, factors, figures_dir)
        if drawn is not None:
            out.append(
                ReportFigure(
                    "Fraction of jumps that worked (not fallen, took off, no error)", *drawn
                )
            )
        for metric, label, _ in MAIN_METRICS:
            drawn = draw_one_factor_lines(rows, factors, metric, label, figures_dir)
            if drawn is not None:
                out.append(
                    ReportFigure(f"{label}: mean and standard deviation over each factor", *drawn)
                )
    return out


__all__ = [
    "MAIN_METRICS",
    "MAX_PAIR_FACTORS",
    "EffectMap",
    "Levels",
    "draw_report_figures",
    "effect_map",
    "effect_summary",
    "factor_levels",
    "one_factor_lines",
    "paired_differences",
    "success_rate",
    "summary_table",
    "sweep_report_html",
]
