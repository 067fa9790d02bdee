"""Throughput of a sweep on 1 and on 2 Dask workers (the same 16 cells), and its scaling.

The sweep: Purple's jump at d = 0.1 m over arm mass scale {1, 2} x controller profile
{paper, armswing} x height {0.10, 0.15} m x AS/NAS (16 jumps, 2 s landing time-out).
Each run starts a fresh ``LocalCluster`` with N single-threaded worker processes into a
fresh directory; cells per minute count the time from the cluster being up to the last
cell written (the start-up is reported apart, ``start_s_*``). 1 and 2 workers alternate
over ``--rounds`` rounds (default 3) and each figure is the median over them.

    python benchmarks/bench_sweep.py [--json]

Keys: machine (the CPU it ran on), cells_per_min_1_worker, cells_per_min_2_workers,
cells_per_min_per_worker (2 workers' cells per minute / 2), scaling_efficiency (= ratio /
2), scaling_efficiency_per_round, wall_s_1_worker, wall_s_2_workers, start_s_1_worker,
start_s_2_workers.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from armswing.machine import machine
from armswing.sweep.engine import run_sweep
from armswing.sweep.spec import sweep_spec_from_table

SPEC = {
    "sweep": {"name": "bench", "scenarios": ["AS", "NAS"]},
    "base": {"jump": {"timeout_after_touchdown_s": 2.0}},
    "factors": {
        "arm_mass_scale": [1.0, 2.0],
        "controller": ["paper", "armswing"],
        "height_m": [0.10, 0.15],
    },
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument(
        "--rounds", type=int, default=3, help="alternating rounds of 1 and 2 workers"
    )
    args = parser.parse_args()
    spec = sweep_spec_from_table(SPEC, "bench_sweep")
    rounds: dict[str, list[float]] = {}
    # Alternate 1 and 2 workers, and take each one's median over the rounds, so that a
    # drift of the host's speed hits both alike.
    for _ in range(args.rounds):
        for workers, key in ((1, "1_worker"), (2, "2_workers")):
            with tempfile.TemporaryDirectory(prefix="armswing-bench-sweep-") as tmp:
                summary = run_sweep(spec, Path(tmp) / "sweep", workers=workers, quiet=True)
            cells_s = summary.wall_s - summary.start_s
            rounds.setdefault(f"cells_per_min_{key}", []).append(summary.ran / cells_s * 60.0)
            rounds.setdefault(f"wall_s_{key}", []).append(summary.wall_s)
            rounds.setdefault(f"start_s_{key}", []).append(summary.start_s)
    result: dict[str, Any] = {"machine": machine()}
    result.update({k: float(np.median(v)) for k, v in rounds.items()})
    result["cells_per_min_per_worker"] = float(result["cells_per_min_2_workers"]) / 2.0
    per_round = [
        b / a / 2.0
        for a, b in zip(
            rounds["cells_per_min_1_worker"], rounds["cells_per_min_2_workers"], strict=True
        )
    ]
    ratio = float(result["cells_per_min_2_workers"]) / float(result["cells_per_min_1_worker"])
    result["scaling_efficiency"] = ratio / 2.0
    result["scaling_efficiency_per_round"] = [round(e, 3) for e in per_round]
    if not args.json:
        for k, v in result.items():
            print(f"{k}: {v}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
