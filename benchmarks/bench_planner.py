"""Wall time of a full three-phase F-SLIP jump plan (paper sec. III), cold and warm.

Cold: the NLPs are built once beforehand; each plan starts IPOPT from the guess computed
from the target. Warm: each plan starts from the solution and multipliers of the plan of a
neighbouring target (the previous one in a walk of +2 mm in h and +1 mm in d per step from
h = 0.15 m, d = 0.1 m), as an online replanner would. Cold targets vary by +-1-2 cm.

    python benchmarks/bench_planner.py [--json] [--solves N] [--arms on|off]

With ``--json`` the last line is one JSON object: cold_median_ms, cold_max_ms,
warm_median_ms, warm_max_ms, build_ms, jump_knots, landing_knots, solves, arm_swing.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from armswing.fslip import JumpPlanner, JumpTarget, PlannerSettings, fslip_params_from_robot
from armswing.robot.robot import load_robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--solves", type=int, default=12, help="solves per mode (>= 10)")
    parser.add_argument("--arms", choices=("on", "off"), default="on")
    args = parser.parse_args()
    arm_swing = args.arms == "on"
    settings = PlannerSettings()
    planner = JumpPlanner(fslip_params_from_robot(load_robot()), settings)
    start = time.perf_counter()
    planner.build()
    build_ms = 1e3 * (time.perf_counter() - start)
    targets = [
        JumpTarget(0.15 + 0.01 * ((i % 5) - 2), 0.10 + 0.01 * ((i % 3) - 1))
        for i in range(args.solves)
    ]

    cold = []
    for target in targets:
        start = time.perf_counter()
        planner.plan(target, arm_swing)
        cold.append(1e3 * (time.perf_counter() - start))

    warm = []
    previous = planner.plan(JumpTarget(0.15, 0.10), arm_swing)
    walk = [JumpTarget(0.15 + 0.002 * (i + 1), 0.10 + 0.001 * (i + 1)) for i in range(args.solves)]
    for target in walk:
        start = time.perf_counter()
        previous = planner.plan(target, arm_swing, warm_start=previous)
        warm.append(1e3 * (time.perf_counter() - start))

    result = {
        "cold_median_ms": statistics.median(cold),
        "cold_max_ms": max(cold),
        "warm_median_ms": statistics.median(warm),
        "warm_max_ms": max(warm),
        "build_ms": build_ms,
        "jump_knots": settings.jump_knots,
        "landing_knots": settings.landing_knots,
        "solves": len(targets),
        "arm_swing": arm_swing,
    }
    if not args.json:
        for key, value in result.items():
            print(f"{key}: {value:.1f}" if isinstance(value, float) else f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
