"""``armswing series-report``: AS and NAS jump series side by side (per jump and overall).

    armswing series-report --as DIR_AS --nas DIR_NAS --out REPORT_DIR

Each DIR is the run directory of ``armswing hop``; writes ``report.html``, ``series.json``
and the CoM path figure (:mod:`armswing.evaluation.series_report`), all or nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path

EXAMPLE = (
    "example: armswing series-report --as runs/hop-as --nas runs/hop-nas --out runs/hop-report"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--as", dest="as_dir", metavar="DIR_AS", help="the AS series' run directory"
    )
    parser.add_argument(
        "--nas", dest="nas_dir", metavar="DIR_NAS", help="the NAS series' run directory"
    )
    parser.add_argument(
        "--out", required=True, metavar="REPORT_DIR", help="where to write the report"
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    from armswing.errors import ConfigError
    from armswing.evaluation.series_report import write_series_report

    dirs = {s: Path(d) for s, d in (("AS", args.as_dir), ("NAS", args.nas_dir)) if d}
    if not dirs:
        raise ConfigError(
            "series-report needs --as DIR and/or --nas DIR (armswing hop run directories)"
        )
    page = write_series_report(dirs, Path(args.out))
    if not args.quiet:
        print(f"series report -> {page}")
    return 0
