"""The sweep report's section for a sweep of the ``paper`` profile's ``[wbc]`` settings:
"The paper's controller, over every tuning" (:mod:`armswing.sweep.tunings`).

:func:`tunings_report` gives the section's HTML, its data (for effects.json), the text of
``best_tuning.toml`` (None if no tuning qualifies), and draws one figure: per factor, the
rate of each outcome over five groups of tunings in the order of its value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from armswing.evaluation import report_kit as kit
from armswing.sweep.tunings import (
    BEST_TUNING_CRITERION,
    OUTCOMES,
    ClaimSummary,
    Fractions,
    Importance,
    Tuning,
    best_tuning,
    best_tuning_toml,
    binned_rates,
    claim_summaries,
    group_tunings,
    importance,
    is_tunings_sweep,
    outcome_fractions,
)

Row = dict[str, Any]
BEST_TUNING_FILE = "best_tuning.toml"


@dataclass(frozen=True)
class TuningsReport:
    html: str
    summary: dict[str, Any]
    best_toml: str | None
    figure: tuple[Path, Path] | None


def _pct(x: float | None) -> str:
    if x is None:
        return "n/a"
    return f"{x:.0%}" if math.isfinite(x) else "n/a"


def _num(x: float) -> str:
    return f"{x:.3g}" if math.isfinite(x) else "n/a"


def _signed_pct(x: float) -> str:
    return f"{x:+.1%}" if math.isfinite(x) else "n/a"


def _fractions_html(f: Fractions) -> kit.Markup:
    cells = [
        ("AS lands", f.as_lands),
        ("NAS lands", f.nas_lands),
        ("both land", f.both_land),
        ("AS comes to rest", f.as_rests),
        ("NAS comes to rest", f.nas_rests),
        ("both come to rest", f.both_rest),
    ]
    return kit.table_html(
        ("tunings", *(k for k, _ in cells)), [(str(f.tunings), *(_pct(v) for _, v in cells))]
    )


def _claims_html(summaries: Sequence[ClaimSummary]) -> kit.Markup:
    rows = []
    for s in summaries:
        d = s.values
        rows.append(
            (
                s.claim.label,
                s.claim.paper,
                str(d.n),
                *(
                    _signed_pct(v) if s.claim.relative else _num(v)
                    for v in (d.minimum, d.q1, d.median, d.q3, d.maximum)
                ),
                _pct(s.direction_fraction),
                _pct(s.magnitude_fraction),
            )
        )
    columns = ("quantity", "paper", "n", "min", "Q1", "median", "Q3", "max")
    return kit.table_html((*columns, "holds in direction", "reaches the size"), rows)


def _importance_html(ranked: Mapping[str, Sequence[Importance]]) -> kit.Markup:
    rows = [
        (
            outcome,
            kit.Markup("<code>{}</code>").format(i.factor),
            f"{_pct(i.low_rate)} ({i.low_n})",
            f"{_pct(i.high_rate)} ({i.high_n})",
            f"{i.difference:+.0%}" if math.isfinite(i.difference) else "n/a",
        )
        for outcome, items in ranked.items()
        for i in items[:5]
    ]
    return kit.table_html(("outcome", "factor", "lower half", "upper half", "upper - lower"), rows)


def _best_html(best: Tuning | None) -> kit.Markup:
    text = kit.paragraph(
        "Best tuning for the NAS jump, by the criterion stated before the study: "
        f"{BEST_TUNING_CRITERION}."
    )
    if best is None:
        return text + kit.paragraph("No tuning qualifies: none came to rest in both scenarios.")
    key = "stabilization_time_sagittal_s"
    values = [
        (kit.Markup("<code>{}</code>").format(f), f"{v:.4g}" if isinstance(v, float) else str(v))
        for f, v in best.factors.items()
    ]
    sample = kit.Markup(
        'Sample {}: NAS {:.4g} s, AS {:.4g} s; written to <a href="{}">{}</a> (a jump config: '
        "<code>armswing compare --config {}</code>)."
    ).format(
        best.index,
        best.mean("NAS", key),
        best.mean("AS", key),
        BEST_TUNING_FILE,
        BEST_TUNING_FILE,
        BEST_TUNING_FILE,
    )
    return kit.join([text, kit.paragraph(sample), kit.table_html(("setting", "value"), values)])


def draw_outcome_rates(
    tunings: Sequence[Tuning], factors: Sequence[str], out_dir: Path
) -> tuple[Path, Path] | None:
    """Per factor, each outcome's rate over five groups of tunings by the factor's value."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    from armswing.sweep.report import _save

    if not tunings or not factors:
        return None
    columns = min(4, len(factors))
    lines = math.ceil(len(factors) / columns)
    fig = Figure(figsize=(2.4 * columns, 1.9 * lines), layout="constrained")
    for k, factor in enumerate(factors):
        ax = fig.add_subplot(lines, columns, k + 1)
        for outcome in OUTCOMES:
            centres, rates = binned_rates(tunings, factor, outcome)
            ax.plot(centres, rates, marker="o", markersize=2.5, label=outcome)
        if all(float(t.factors[factor]) > 0 for t in tunings):
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(factor.removeprefix("wbc."), fontsize=6)
        if k == 0:
            ax.set_ylabel("fraction of tunings")
            ax.legend(fontsize=5)
    return _save(fig, out_dir, "tunings_outcome_rates")


def tunings_report(
    rows: Sequence[Row],
    factors: Sequence[str],
    base_wbc: Mapping[str, Any],
    sweep_name: str,
    figures_dir: Path | None = None,
) -> TuningsReport:
    """The section of a tuning sweep (module docstring); draws its figure into
    ``figures_dir`` when given."""
    tunings = group_tunings(rows, factors)
    fractions = outcome_fractions(tunings)
    claims = claim_summaries(tunings)
    ranked = {o: importance(tunings, factors, o) for o in OUTCOMES}
    best = best_tuning(tunings)
    seeds = sorted({len(t.nas_rows) for t in tunings})
    figure = draw_outcome_rates(tunings, factors, figures_dir) if figures_dir else None
    body = [
        kit.heading(2, "The paper's controller, over every tuning"),
        kit.paragraph(
            kit.Markup(
                "{} tunings (samples) of the paper profile's settings, each run in AS and NAS "
                "with {} seed(s). Per scenario a tuning <em>lands</em> when every seed took off "
                "and did not fall (status ok, not_at_rest or off_target) and <em>comes to "
                "rest</em> when every seed is ok."
            ).format(fractions.tunings, "/".join(map(str, seeds)) or 0)
        ),
        _fractions_html(fractions),
        kit.heading(3, "The paper's claims, within the tunings where both come to rest"),
        kit.paragraph(
            "Each tuning's value is computed from its AS and NAS means over its seeds; "
            "relative changes are (AS - NAS) / NAS."
        ),
        _claims_html(claims),
        kit.heading(3, "Which settings decide landing and rest"),
        kit.paragraph(
            "Per factor, an outcome's rate over the tunings with the factor below and above "
            "the median of its values (the counts in brackets); the five factors with the "
            "largest difference per outcome."
        ),
        _importance_html(ranked),
        kit.heading(3, "The best tuning found"),
        _best_html(best),
    ]
    if figure is not None:
        body.append(
            kit.figure_html(
                f"figures/{figure[0].name}",
                "Per factor, the fraction of tunings that land / come to rest, over five "
                "equal groups of tunings in the order of its value",
                alt="outcome rates per factor",
                link=f"figures/{figure[1].name}",
                wide=True,
            )
        )
    summary = {
        "fractions": asdict(fractions),
        "claims": [
            {
                "claim": s.claim.key,
                "label": s.claim.label,
                "paper": s.claim.paper,
                **asdict(s.values),
                "direction_fraction": s.direction_fraction,
                "magnitude_fraction": s.magnitude_fraction,
            }
            for s in claims
        ],
        "importance": {
            o: [{**asdict(i), "difference": i.difference} for i in items]
            for o, items in ranked.items()
        },
        "best_tuning_criterion": BEST_TUNING_CRITERION,
        "best_tuning": None if best is None else {"sample": best.index, "factors": best.factors},
    }
    toml = best_tuning_toml(best, base_wbc, sweep_name) if best is not None else None
    return TuningsReport(kit.join(body), summary, toml, figure)


def tunings_section(
    rows: Sequence[Row], factors: Sequence[str], record: Mapping[str, Any], report_dir: Path
) -> TuningsReport | None:
    """For the sweep of ``record`` (its sweep.json), the tunings section if it is a tuning
    sweep (:func:`~armswing.sweep.tunings.is_tunings_sweep`), its figure drawn and
    ``best_tuning.toml`` written into ``report_dir``; None otherwise."""
    base_wbc = record.get("base_wbc")
    if base_wbc is None or not is_tunings_sweep(factors, base_wbc):
        return None
    figures_dir = report_dir / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    import matplotlib as mpl

    from armswing.evaluation.figures import PAPER_STYLE

    with mpl.rc_context(PAPER_STYLE):
        report = tunings_report(rows, factors, base_wbc, str(record["name"]), figures_dir)
    if report.best_toml is not None:
        (report_dir / BEST_TUNING_FILE).write_text(report.best_toml)
    return report


__all__ = [
    "BEST_TUNING_FILE",
    "TuningsReport",
    "draw_outcome_rates",
    "tunings_report",
    "tunings_section",
]
