"""A new process loads the whole compiled tick from numba's cache: it compiles nothing.

The tasks' composed function is generated source (armswing.wbc.tasks.compose); numba
caches only functions with a source file, so unless it is written to one, every process
compiles it again (8-20 s). numba sends a compile event for each function it compiles and
none for one it loads from its cache; the warm-up reports the functions of those events.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import armswing
from armswing import numba_cache
from armswing.wbc.tasks import compose
from armswing.wbc.tasks.base import KERNELS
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


def _module_function(path: Path, body: str) -> Callable[..., None]:
    """The function ``kernel`` of a module file written here with ``body``."""
    path.write_text(f"def kernel(kin, p, frame, out):\n    {body}\n")
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    function: Callable[..., None] = module.kernel
    return function


def test_the_key_follows_each_kernels_module_source(tmp_path: Path) -> None:
    source = compose.composed_source(tuple(KERNELS))
    one = _module_function(tmp_path / "toy_one.py", "out.drift[0] = 1.0")
    key = compose.composition_key((*KERNELS, one), source)
    assert key is not None and key != compose.composition_key(tuple(KERNELS), source)
    assert compose.composition_key((*KERNELS, one), source) == key  # the same set: the same
    edited = _module_function(tmp_path / "toy_one.py", "out.drift[0] = 2.0")
    assert compose.composition_key((*KERNELS, edited), source) not in (key, None)
    namespace: dict[str, Any] = {}
    exec(compile("def kernel(kin, p, frame, out): pass", "<prompt>", "exec"), namespace)
    assert compose.composition_key((*KERNELS, namespace["kernel"]), source) is None


def test_composed_modules_go_where_numba_caches(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(numba_cache, "COMPOSED_DIR", tmp_path / "package")
    monkeypatch.setattr(compose.numba_config, "CACHE_DIR", "")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "user"))
    assert compose.composed_dir() == tmp_path / "package"  # the package can be written
    monkeypatch.setattr(compose.numba_config, "CACHE_DIR", str(tmp_path / "numba"))
    assert compose.composed_dir() == tmp_path / "numba" / compose.COMPOSED_DIR_NAME
    monkeypatch.setattr(compose.numba_config, "CACHE_DIR", "")
    (tmp_path / "read-only").write_text("")  # no folder can be made under a file
    monkeypatch.setattr(numba_cache, "COMPOSED_DIR", tmp_path / "read-only" / "composed")
    assert compose.composed_dir() == tmp_path / "user" / "armswing" / compose.COMPOSED_DIR_NAME
    written = compose.composed_module("0123", "def evaluate_tasks(): pass\n")
    assert written is not None
    assert written[1].read_text(encoding="utf-8") == "def evaluate_tasks(): pass\n"
    assert [p.name for p in written[1].parent.iterdir()] == ["evaluate_tasks_0123.py"]
