"""The margin check (``make margins``): every built-in robot's nominal AS and NAS jump and
Purple's 3-jump series, under K seeds of sensor noise and under each OpenBLAS core type.

    python benchmarks/margins.py [--seeds K] [--core-types Haswell,Sandybridge,Prescott]
                                 [--robots purple,minibiped,icub] [--no-series] [--workers N]
                                 [--json]

Prints one line per run (landed or how it ended, reached height and distance, QP fallback
ticks) and per jump the spread (max - min) of the reached height and distance over its
landed variants; with ``--json`` the last line is one JSON object: ``{"machine": ...,
"runs": [...], "jumps": {...}, "all_landed": bool, "spread_goal_m": 0.005,
"all_spreads_ok": bool}``. Each core type's runs go to processes started with
``OPENBLAS_CORETYPE`` set; the others to processes with it unset (the machine's own
kernel). See :mod:`armswing.experiment.margins`.
"""

from __future__ import annotations

import argparse
import json
import time

from armswing.experiment.margins import (
    CORE_TYPES,
    NOISE_Q_RAD,
    NOMINAL_TARGETS,
    SPREAD_GOAL_M,
    execute,
    margin_runs,
    spreads,
)
from armswing.machine import machine


def _names(value: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in value.split(",") if n.strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="noise seeds per jump (default 5)")
    parser.add_argument("--noise-q", type=float, default=NOISE_Q_RAD, help="rad (default 1e-4)")
    parser.add_argument("--core-types", default=",".join(CORE_TYPES))
    parser.add_argument("--robots", default=",".join(NOMINAL_TARGETS))
    parser.add_argument("--no-series", action="store_true", help="leave out Purple's series")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    runs = margin_runs(
        seeds=range(args.seeds),
        core_types=_names(args.core_types),
        robots=_names(args.robots),
        series=not args.no_series,
        noise_q_rad=args.noise_q,
    )
    start = time.perf_counter()
    rows = execute(runs, workers=args.workers)
    wall = time.perf_counter() - start
    for row in rows:
        print(
            f"{row['jump']:22s} {row['variant']:32s} {'landed' if row['landed'] else row['end']:10s}"
            f" {row['status']:12s}"
            f" h {row['height_m']:.4f} m  d {row['distance_m']:.4f} m  "
            f"fallbacks {row['qp_fallbacks']}"
        )
    jumps = spreads(rows)
    for name, entry in jumps.items():
        print(
            f"{name:22s} landed {entry['landed']}/{entry['runs']}  height spread "
            f"{1e3 * entry['height_spread_m']:.2f} mm  distance spread "
            f"{1e3 * entry['distance_spread_m']:.2f} mm"
            + (f"  not landed: {', '.join(entry['not_landed'])}" if entry["not_landed"] else "")
        )
    if args.json:
        print(
            json.dumps(
                {
                    "machine": machine(),
                    "noise_q_rad": args.noise_q,
                    "wall_s": wall,
                    "runs": rows,
                    "jumps": jumps,
                    "all_landed": all(e["all_landed"] for e in jumps.values()),
                    "spread_goal_m": SPREAD_GOAL_M,
                    "all_spreads_ok": all(e["spread_ok"] for e in jumps.values()),
                }
            )
        )


if __name__ == "__main__":
    main()
