"""Wall time of the AS + NAS jump pair (paper sec. V) and each run's real-time factor.

Runs the closed loop of one AS jump, then one NAS jump, at the default target
(h = 0.15 m, d = 0.1 m), planning included, and times each run and the pair. The
real-time factor is simulated time over the closed loop's wall time (as the run reports
it in ``result.real_time_factor``; > 1 is faster than real time).

    python benchmarks/bench_jump.py [--json]

With ``--json`` the last line is one JSON object: pair_wall_s, as_wall_s, nas_wall_s,
as_real_time_factor, nas_real_time_factor.
"""

from __future__ import annotations

import argparse
import json
import time

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import run_jump


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    args = parser.parse_args()
    result: dict[str, float | None] = {}
    pair_start = time.perf_counter()
    for scenario in ("AS", "NAS"):
        start = time.perf_counter()
        outcome = run_jump(JumpConfig(scenario=scenario))
        key = scenario.lower()
        result[f"{key}_wall_s"] = time.perf_counter() - start
        result[f"{key}_real_time_factor"] = outcome.metadata["result"]["real_time_factor"]
    result["pair_wall_s"] = time.perf_counter() - pair_start
    if not args.json:
        for key, value in result.items():
            print(f"{key}: {value:.3f}" if isinstance(value, float) else f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
