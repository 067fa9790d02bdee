"""Wall time of the AS + NAS jump pair (paper sec. V) and each run's real-time factor.

Runs the closed loop of one AS jump, then one NAS jump, at the default target
(h = 0.15 m, d = 0.1 m), planning included, and times each run and the pair. The
real-time factor is simulated time over the closed loop's wall time (as the run reports
it in ``result.real_time_factor``; > 1 is faster than real time).

    python benchmarks/bench_jump.py [--json] [--parts]

The controller's compiled kernels are loaded first (``ensure_compiled``, as ``armswing
jump`` does before its run), so that the first run's loop does not pay for loading them;
``kernel_load_s`` is how long that took (a compilation, if the cache lacked them). A fresh
Python process then loads them again (``python -m armswing.wbc.warmup --json``):
``second_process_kernel_load_s`` is its warm-up alone, from numba's on-disk cache, what
every later ``armswing jump`` pays, and ``second_process_compiled`` the number of
functions it compiled all the same (0 when everything came from the cache).

With ``--json`` the last line is one JSON object: machine (the CPU it ran on),
pair_wall_s, as_wall_s, nas_wall_s, as_real_time_factor, nas_real_time_factor,
kernel_load_s, second_process_kernel_load_s, second_process_compiled, and per scenario
(``as_``, ``nas_``) from one more run with only MuJoCo's ``mj_step`` timed: ``tick_us``
(the closed loop's tick), ``physics_us`` (its ``mj_step`` calls) and
``tick_over_physics`` (their ratio, measured in the same run). With ``--parts`` each scenario is run once more
with timers around the parts of the control tick, which adds, per scenario (``as_``,
``nas_``), the mean wall time per tick [us] of: ``parts_tick_us`` (the whole closed loop
with the timers on),
``mj_step_us`` (MuJoCo's physics steps), ``step_other_us`` (the rest of the backend's step:
actuator model, checks), ``observe_us`` (the observation after a step), ``state_us`` (the
robot state update), ``references_us``, ``controller_us`` (the WBC), ``log_us`` (the log
row) and ``other_us`` (the rest of the loop). The timers cost a little themselves, so the
timed runs above are made without them.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import mujoco

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.experiment.runner import run_jump
from armswing.machine import machine
from armswing.sim.mujoco_backend import MujocoBackend
from armswing.wbc import PhaseController
from armswing.wbc.warmup import ensure_compiled

# Part name -> (owner, attribute): the callables timed by --parts.
TIMED_PARTS: dict[str, tuple[Any, str]] = {
    "mj_step": (mujoco, "mj_step"),
    "step": (MujocoBackend, "step"),
    "observe": (MujocoBackend, "observe"),
    "state": (JumpRun, "_update_states"),
    "references": (JumpRun, "_references"),
    "controller": (PhaseController, "compute"),
    "log": (JumpRun, "_log_tick"),
}


def _timed(function: Callable[..., Any], totals: dict[str, float], part: str) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            totals[part] += time.perf_counter() - start

    return wrapper


@contextmanager
def part_timers() -> Iterator[dict[str, float]]:
    """Wrap each of :data:`TIMED_PARTS` with a timer; yields the total seconds per part."""
    totals = dict.fromkeys(TIMED_PARTS, 0.0)
    originals = {part: getattr(owner, name) for part, (owner, name) in TIMED_PARTS.items()}
    try:
        for part, (owner, name) in TIMED_PARTS.items():
            setattr(owner, name, _timed(originals[part], totals, part))
        yield totals
    finally:
        for part, (owner, name) in TIMED_PARTS.items():
            setattr(owner, name, originals[part])


def tick_parts_us(scenario: str) -> dict[str, float]:
    """Mean wall time per control tick [us] of each part of one run's closed loop."""
    run = JumpRun(JumpConfig(scenario=scenario))
    with part_timers() as totals:
        # The reset's observation and state update come before the loop's clock starts.
        outcome = run.run()
        result = outcome.metadata["result"]
    ticks, wall_s = result["ticks"], result["wall_s"]
    per_tick = {part: 1e6 * total / ticks for part, total in totals.items()}
    step_us = per_tick.pop("step")
    parts = {
        "tick_us": 1e6 * wall_s / ticks,
        "mj_step_us": per_tick["mj_step"],
        "step_other_us": step_us - per_tick["mj_step"] - per_tick["observe"],
        **{f"{part}_us": per_tick[part] for part in TIMED_PARTS if part not in ("mj_step", "step")},
    }
    parts["other_us"] = (
        parts["tick_us"]
        - step_us
        - sum(per_tick[p] for p in ("state", "references", "controller", "log"))
    )
    return parts


def tick_over_physics(scenario: str) -> dict[str, float]:
    """One more run with only MuJoCo's ``mj_step`` timed (one timer pair a call): the
    closed loop's tick [us], its physics (the tick's ``mj_step`` calls) [us] and their
    ratio, all from the same run in this process."""
    totals = {"mj_step": 0.0}
    original = mujoco.mj_step
    mujoco.mj_step = _timed(original, totals, "mj_step")
    try:
        result = JumpRun(JumpConfig(scenario=scenario)).run().metadata["result"]
    finally:
        mujoco.mj_step = original
    tick_us = 1e6 * result["wall_s"] / result["ticks"]
    physics_us = 1e6 * totals["mj_step"] / result["ticks"]
    return {"tick_us": tick_us, "physics_us": physics_us, "tick_over_physics": tick_us / physics_us}


def second_process_warm_up() -> dict[str, Any]:
    """The warm-up of a fresh process (``python -m armswing.wbc.warmup --json``): its
    seconds and what it compiled; this process's environment, so the same package."""
    done = subprocess.run(
        [sys.executable, "-m", "armswing.wbc.warmup", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    report: dict[str, Any] = json.loads(done.stdout.splitlines()[-1])
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument(
        "--parts", action="store_true", help="also time the parts of the tick (one more run each)"
    )
    args = parser.parse_args()
    result: dict[str, Any] = {"machine": machine()}
    kernel_load_s = ensure_compiled()
    second = second_process_warm_up()
    pair_start = time.perf_counter()
    for scenario in ("AS", "NAS"):
        start = time.perf_counter()
        outcome = run_jump(JumpConfig(scenario=scenario))
        key = scenario.lower()
        result[f"{key}_wall_s"] = time.perf_counter() - start
        result[f"{key}_real_time_factor"] = outcome.metadata["result"]["real_time_factor"]
    result["pair_wall_s"] = time.perf_counter() - pair_start
    result["kernel_load_s"] = kernel_load_s
    result["second_process_kernel_load_s"] = second["seconds"]
    result["second_process_compiled"] = len(second["compiled"])
    for scenario in ("AS", "NAS"):
        ratio = tick_over_physics(scenario)
        result.update({f"{scenario.lower()}_{k}": v for k, v in ratio.items()})
    if args.parts:
        for scenario in ("AS", "NAS"):
            key = scenario.lower()
            parts = tick_parts_us(scenario)
            # The parts run's own tick (timed with the parts' clocks) beside the ratio's.
            parts["parts_tick_us"] = parts.pop("tick_us", float("nan"))
            result.update({f"{key}_{k}": v for k, v in parts.items()})
    if not args.json:
        for key, value in result.items():
            print(f"{key}: {value:.3f}" if isinstance(value, float) else f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
