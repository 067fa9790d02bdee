"""Solve time of the whole-body jump program (issue 24, item 5), cold and warm, per robot.

Cold: a fresh :class:`~armswing.wholebody.WholeBodyPlanner` plans the target with the
paper's virtual-energy objective (eq. 11), from the F-SLIP guess: ``cold_total_s`` counts
everything (the model, the program and its IPOPT solver built, the F-SLIP plan, the
solve), ``cold_solve_s`` the IPOPT solve alone. Warm: the same program resolved for a
neighbouring target (+2 mm in h, +1 mm in d) from the cold optimum's primal and
multipliers, as a replanner would.

    python benchmarks/bench_wholebody.py [--json] [--robots purple,minibiped,...]
        [--height M] [--distance M]

With ``--json`` the last line is one JSON object: machine, target, and per robot:
cold_total_s, cold_build_s, cold_solve_s, cold_iterations, warm_solve_s, warm_iterations,
knots, variables, constraints, apex_m (or error, when the target does not plan).
IPOPT runs on one thread (MUMPS, no OpenMP).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")

from armswing.errors import ArmswingError
from armswing.machine import machine
from armswing.robot.config import ROBOTS_DIR
from armswing.robot.robot import load_robot
from armswing.wholebody import Objective, WholeBodyPlanner

ROBOTS = ("purple", "minibiped", "icub", "romeo")


def bench_robot(name: str, height_m: float, distance_m: float) -> dict[str, Any]:
    robot = load_robot(ROBOTS_DIR / name / f"{name}.toml")
    start = time.perf_counter()
    planner = WholeBodyPlanner(robot)
    planner.nlp(Objective.ENERGY, True).solver(False)
    build_s = time.perf_counter() - start
    try:
        cold = planner.plan(distance_m, height_m, Objective.ENERGY, arm_swing=True)
    except ArmswingError as e:
        return {"error": str(e), "cold_build_s": build_s}
    total_s = time.perf_counter() - start
    out: dict[str, Any] = {
        "cold_total_s": total_s,
        "cold_build_s": build_s,
        "cold_solve_s": cold.solver["solve_time_s"],
        "cold_iterations": cold.solver["iterations"],
        "knots": cold.solver["knots"],
        "variables": cold.solver["variables"],
        "constraints": cold.solver["constraints"],
        "apex_m": cold.apex_m,
    }
    planner.nlp(Objective.ENERGY, True).solver(True)  # the warm solver is built apart
    try:
        warm = planner.plan(
            distance_m + 0.001, height_m + 0.002, Objective.ENERGY, True, warm_start=cold
        )
    except ArmswingError as e:
        out["warm_error"] = str(e)
    else:
        out["warm_solve_s"] = warm.solver["solve_time_s"]
        out["warm_iterations"] = warm.solver["iterations"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--robots", default=",".join(ROBOTS))
    parser.add_argument("--height", type=float, default=0.15, help="apex above standing [m]")
    parser.add_argument("--distance", type=float, default=0.10, help="distance [m]")
    args = parser.parse_args()
    result: dict[str, Any] = {
        "machine": machine(),
        "target": {"height_m": args.height, "distance_m": args.distance},
        "robots": {},
    }
    for name in args.robots.split(","):
        row = bench_robot(name, args.height, args.distance)
        result["robots"][name] = row
        if "error" in row:
            print(f"{name}: {row['error']}")
        else:
            print(
                f"{name}: cold {row['cold_total_s']:.2f} s (solve {row['cold_solve_s']:.2f} s, "
                f"{row['cold_iterations']} it), warm {row.get('warm_solve_s', float('nan')):.2f} s "
                f"({row.get('warm_iterations', '-')} it), {row['knots']} knots"
            )
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
