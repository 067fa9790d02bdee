"""Compile the controller's kernels ahead of the first run: ``python -m armswing.wbc.warmup``.

The compiled tick (the tasks' kernels, their composition :mod:`armswing.wbc.tasks.compose`
and :mod:`armswing.wbc.solvers.reduced_qp`, numba with an on-disk cache) is compiled on
its first call, about 50 s on 2 cores in a fresh environment, and loaded from the cache in every
process after that (well under 1 s). ``make setup`` runs this once, so that a jump or the
test suite starts from the cache. One tick of every controller on Purple, in every contact
set, meets every kernel and every type it is called with.

    python -m armswing.wbc.warmup [--json]

says whether it compiled or loaded; ``--json`` prints :class:`WarmUp` as one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numba.core import event

from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot, load_robot
from armswing.wbc.controllers import (
    FlightController,
    JumpingController,
    LandingController,
    StandingController,
)
from armswing.wbc.state import RobotState


def warm_up(robot: Robot | None = None) -> float:
    """Run one tick of each controller in each contact set; returns the seconds it took."""
    start = time.perf_counter()
    robot = robot or load_robot()
    state = RobotState(robot, robot.posture("standing"), np.zeros(robot.nv))
    ActuatorModel(robot.limits).apply(np.zeros(robot.nu), np.ones(robot.nu))
    for controller in (
        StandingController(robot),
        JumpingController(robot),
        FlightController(robot),
        LandingController(robot, arm_swing=False),
    ):
        for contacts in ((True, True), (True, False), (False, False)):
            controller.compute(state, contacts=contacts)
            controller.qp.build(state, controller.tasks, contacts)
            controller.qp.solve(controller.qp.build(state, controller.tasks, contacts))
    return time.perf_counter() - start


@dataclass(frozen=True)
class WarmUp:
    """What a warm-up did.

    Attributes:
        seconds: How long it took.
        compiled: The functions numba compiled (``module.qualname``), not loaded from its
            cache; empty when everything came from the cache.
        uncached: Those of ``compiled`` that numba cannot cache (compiled in every process).
    """

    seconds: float
    compiled: tuple[str, ...] = ()
    uncached: tuple[str, ...] = ()


def _name(dispatcher: Any) -> str:
    function = dispatcher.py_func
    return f"{function.__module__}.{function.__qualname__}"


class _Compiles(event.Listener):
    """numba's compile events, outermost only: a function compiled for one it is called
    from (numba's own overloads, a kernel) is part of that one's compilation. numba sends
    them for a function it compiles, none for one it loads from its cache."""

    def __init__(self) -> None:
        self.depth = 0
        self.compiled: list[Any] = []

    def on_start(self, ev: event.Event) -> None:
        if self.depth == 0:
            self.compiled.append(ev.data["dispatcher"])
        self.depth += 1

    def on_end(self, ev: event.Event) -> None:
        self.depth -= 1


@contextmanager
def recording_compiles() -> Iterator[list[Any]]:
    """Yield the list of the dispatchers numba compiles (outermost) inside the block."""
    listener = _Compiles()
    with event.install_listener("numba:compile", listener):
        yield listener.compiled


def timed_warm_up() -> WarmUp:
    """:func:`warm_up`, and what numba compiled in it and whether it could cache it."""
    with recording_compiles() as compiled:
        seconds = warm_up()
    names = tuple(dict.fromkeys(_name(d) for d in compiled))
    # No index file after the fact: no cache (numba may also refuse to save one).
    uncached = tuple(dict.fromkeys(_name(d) for d in compiled if not _has_index(d)))
    return WarmUp(seconds, names, uncached)


def kernels_cached() -> bool:
    """Whether the compiled tick's on-disk cache exists (it may still be stale): the QP
    core's, the composed tasks' and the composed constraints' index files, wherever numba
    keeps them."""
    from armswing.wbc.constraint_table import constraint_evaluator
    from armswing.wbc.solvers import reduced_qp
    from armswing.wbc.tasks.compose import evaluator

    return all(_has_index(d) for d in (reduced_qp.tick_core, evaluator(), constraint_evaluator()))


def _has_index(dispatcher: Any) -> bool:
    """Whether numba's cache holds an index file for this function."""
    folder = dispatcher.stats.cache_path
    if folder is None:
        return False
    stem = Path(dispatcher.py_func.__code__.co_filename).stem
    return any(Path(folder).glob(f"{stem}.{dispatcher.py_func.__qualname__}-*.nbi"))


def compile_notice(done: WarmUp) -> str | None:
    """What to tell of a warm-up: None when nothing was compiled (all loaded)."""
    if not done.compiled:
        return None
    if done.uncached:
        where = f"not cached, compiled in every process: {', '.join(done.uncached)}"
    else:
        where = "cached from now on"
    return f"armswing: compiled the controller's kernels in {done.seconds:.1f} s ({where})"


def ensure_compiled(say: Callable[[str], None] | None = None) -> float:
    """Compile (or load) the controller's kernels now, telling ``say`` when it compiles.

    Returns:
        The seconds it took.
    """
    if say is not None and not kernels_cached():
        say("armswing: compiling the controller's kernels (once, about a minute) ...")
    done = timed_warm_up()
    notice = compile_notice(done)
    if say is not None and notice is not None:
        say(notice)
    return done.seconds


def main(argv: list[str] | None = None) -> None:
    """``python -m armswing.wbc.warmup [--json]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print what it did as JSON")
    args = parser.parse_args(argv)
    done = timed_warm_up()
    if args.json:
        print(json.dumps(asdict(done)))
        return
    notice = compile_notice(done)
    print(notice or f"armswing: controller kernels loaded from the cache in {done.seconds:.1f} s")


if __name__ == "__main__":
    main()
