"""A new process loads the whole compiled tick from numba's cache: it compiles nothing.

The tasks' composed function is generated source (armswing.wbc.tasks.compose); numba
caches only functions with a source file, so unless it is written to one, every process
compiles it again (8-20 s). numba sends a compile event for each function it compiles and
none for one it loads from its cache; the warm-up reports the functions of those events.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import armswing
from armswing.wbc.warmup import warm_up

# In the second process: the warm-up's report, and the composed function's cache hits.
SECOND_PROCESS = """
import json
from armswing.wbc.tasks.compose import evaluator
from armswing.wbc.warmup import timed_warm_up
done = timed_warm_up()
hits = sum(evaluator().stats.cache_hits.values())
print(json.dumps({"compiled": done.compiled, "evaluate_tasks_cache_hits": hits}))
"""


def _second_process() -> dict[str, object]:
    """Run :data:`SECOND_PROCESS` in a fresh interpreter on this checkout's package."""
    src = str(Path(armswing.__file__).resolve().parents[1])
    path = os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p)
    done = subprocess.run(
        [sys.executable, "-c", SECOND_PROCESS],
        env={**os.environ, "PYTHONPATH": path},
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    report: dict[str, object] = json.loads(done.stdout.splitlines()[-1])
    return report


def test_a_second_process_compiles_nothing_of_the_tick() -> None:
    warm_up()  # this process compiles (and caches) whatever the cache lacks
    report = _second_process()
    assert report["compiled"] == []
    assert report["evaluate_tasks_cache_hits"] == 1
