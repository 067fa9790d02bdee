"""Each robot's highest jump, planned and tracked in MuJoCo (issue 24).

    python benchmarks/highest_closed_loop.py --out DIR [--workers 2] [--json]
                                             [--robots purple minibiped icub]
                                             [--planner wholebody|fslip]

For each robot at its distance (Purple's 0.1 m, the others' nominal ones of
:data:`armswing.experiment.margins.NOMINAL_TARGETS`), AS and NAS:
``armswing jump --planner PLANNER --height highest`` (default: ``wholebody``) into
``DIR/ROBOT_AS|NAS``. Each row
gives the planned apex (run.json's plan), the simulated apex and their ratio (the issue's
"at least 90 % of the planned height"), how the jump ended, the plan's solve time and the
run's wall time; last, with ``--json``, one JSON object: the rows and ``all_reach_90``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from armswing.experiment.margins import NOMINAL_TARGETS
from armswing.machine import machine

HEIGHT_FRACTION = 0.9


def run_one(out_dir: Path, robot: str, scenario: str, planner: str) -> dict[str, Any]:
    """One highest jump in a process of its own; its row."""
    distance = NOMINAL_TARGETS[robot][1]
    run_dir = out_dir / f"{robot}_{scenario}"
    cmd = [
        sys.executable,
        "-m",
        "armswing.cli",
        "jump",
        "--planner",
        planner,
        "--height",
        "highest",
        "--robot",
        robot,
        "--distance",
        f"{distance:g}",
        "--arms",
        "on" if scenario == "AS" else "off",
        "--out",
        str(run_dir),
        "--force",
        "--quiet",
    ]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall_s = time.perf_counter() - start
    row: dict[str, Any] = {
        "robot": robot,
        "planner": planner,
        "scenario": scenario,
        "distance_m": distance,
    }
    if not (run_dir / "run.json").is_file():  # a fall exits 3 and writes its run
        row.update(error=(done.stderr.strip().splitlines() or ["?"])[-1], wall_s=wall_s)
        return row
    meta = json.loads((run_dir / "run.json").read_text())
    plan, result = meta["plan"], meta["result"]
    planned = plan["apex_m"] if "apex_m" in plan else plan["height_m"]  # whole-body, F-SLIP
    row.update(
        planned_apex_m=planned,
        height_m=result["height_m"],
        fraction_of_plan=result["height_m"] / planned,
        status=result["status"],
        end=result["end"],
        fell=result["fell"],
        landing_error_m=result["landing_error_m"],
        plan_solve_s=plan.get("solver", {}).get("solve_time_s"),
        wall_s=wall_s,
    )
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=Path, help="folder for the runs")
    parser.add_argument("--robots", nargs="+", default=["purple", "minibiped", "icub"])
    parser.add_argument("--workers", type=int, default=2, help="jumps run at once")
    parser.add_argument("--planner", choices=("wholebody", "fslip"), default="wholebody")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    args = parser.parse_args()
    jobs = [(robot, s) for robot in args.robots for s in ("AS", "NAS")]
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(lambda job: run_one(args.out, *job, args.planner), jobs))
    for row in rows:
        print(json.dumps(row))
    if args.json:
        reach = [r.get("fraction_of_plan", 0.0) >= HEIGHT_FRACTION for r in rows]
        print(json.dumps({"machine": machine(), "rows": rows, "all_reach_90": all(reach)}))


if __name__ == "__main__":
    main()
