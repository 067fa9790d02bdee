"""``armswing sweep-report DIR``: effect maps of a sweep (:mod:`armswing.sweep.report`).

    armswing sweep-report sweeps/effect [--out DIR/report] [--quiet]

Reads the sweep's rows (``results.parquet``, or the cells done so far), and writes
``report.html``, ``effects.json`` (the overall AS-minus-NAS figures) and ``figures/``
(PNG and SVG), all or nothing; for a sweep of the paper profile's ``[wbc]`` settings also
the section "The paper's controller, over every tuning" and ``best_tuning.toml``
(:mod:`armswing.sweep.tunings_report`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

EXAMPLE = "example: armswing sweep-report sweeps/effect"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("directory", metavar="DIR", help="a sweep directory (armswing sweep --out)")
    parser.add_argument(
        "--out", default=None, metavar="REPORT_DIR", help="where to write (default: DIR/report)"
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")


def write_sweep_report(directory: Path, out: Path | None = None) -> Path:
    """Write the report of the sweep in ``directory``; returns its ``report.html``."""
    from armswing.errors import OutputError
    from armswing.outputs import atomic_directory
    from armswing.sweep.engine import SWEEP_FILE, read_dataset
    from armswing.sweep.reach_report import reach_section
    from armswing.sweep.report import (
        MAIN_METRICS,
        draw_report_figures,
        effect_summary,
        sweep_report_html,
    )
    from armswing.sweep.seed_intervals import combinations_summary, has_seeds
    from armswing.sweep.tunings_report import tunings_section

    directory = Path(directory)
    record_path = directory / SWEEP_FILE
    if not record_path.is_file():
        raise OutputError(f"'{directory}' is not a sweep directory: it has no {SWEEP_FILE}")
    record = json.loads(record_path.read_text())
    rows = read_dataset(directory).to_pylist()
    factors = list(record["factors"])
    out = Path(out) if out is not None else directory / "report"
    with atomic_directory(out) as tmp:
        figures = draw_report_figures(rows, factors, tmp / "figures")
        tunings = tunings_section(rows, factors, record, tmp)
        sections = [tunings.html] if tunings is not None else []
        reach = reach_section(rows, factors)
        if reach is not None:
            sections.insert(0, reach)
        text = sweep_report_html(
            record["name"], rows, factors, record["cells"], figures, tmp, sections
        )
        (tmp / "report.html").write_text(text)
        summary = {"name": record["name"], "cells_done": len(rows), "cells": record["cells"]}
        summary["effects"] = effect_summary(rows, factors)
        if tunings is not None:
            summary["tunings"] = tunings.summary
        if has_seeds(rows, factors):
            summary["per_combination"] = combinations_summary(
                rows, factors, [m for m, _, _ in MAIN_METRICS]
            )
        (tmp / "effects.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return out / "report.html"


def run(args: argparse.Namespace) -> int:
    page = write_sweep_report(Path(args.directory), Path(args.out) if args.out else None)
    if not args.quiet:
        print(f"sweep report -> {page}")
    return 0
