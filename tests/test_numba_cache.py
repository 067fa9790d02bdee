"""The numba cache is dropped when a source its compiled functions depend on changes.

numba checks a cached function against its own file only; a change in a file it calls
into (a constraint's rows, called by the QP core) must still reach the next run.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from armswing import numba_cache


@pytest.fixture
def package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "wbc" / "__pycache__").mkdir(parents=True)
    (tmp_path / "robot" / "__pycache__").mkdir(parents=True)
    (tmp_path / "wbc" / "core.py").write_text("def core(): return rows()\n")
    (tmp_path / "wbc" / "rows.py").write_text("def rows(): return 1\n")
    (tmp_path / "robot" / "info.py").write_text("BASE_NV = 6\n")
    monkeypatch.setattr(numba_cache, "PACKAGE", tmp_path)
    monkeypatch.setattr(numba_cache, "SOURCES", ("wbc", "robot/info.py"))
    monkeypatch.setattr(numba_cache, "STAMP", tmp_path / "wbc" / "__pycache__" / "stamp")
    monkeypatch.setattr(numba_cache, "COMPOSED_DIR", tmp_path / "wbc" / "__pycache__" / "composed")
    return tmp_path


def _cache(package: Path) -> list[Path]:
    files = [package / "wbc" / "__pycache__" / f"core.core-1.py311.{ext}" for ext in ("nbi", "nbc")]
    for f in files:
        f.write_bytes(b"compiled")
    return files


def test_a_change_in_a_called_file_drops_the_callers_cache(package: Path) -> None:
    assert numba_cache.clear_if_sources_changed()  # no stamp yet: cleared, stamped
    cached = _cache(package)
    assert not numba_cache.clear_if_sources_changed()  # nothing changed: the cache stays
    assert all(f.exists() for f in cached)
    (package / "wbc" / "rows.py").write_text("def rows(): return 2\n")  # only the callee
    assert numba_cache.clear_if_sources_changed()
    assert not any(f.exists() for f in cached)
    cached = _cache(package)
    (package / "robot" / "info.py").write_text("BASE_NV = 7\n")  # a constant they read
    assert numba_cache.clear_if_sources_changed()
    assert not any(f.exists() for f in cached)


def test_a_change_drops_the_composed_modules_and_their_cache(package: Path) -> None:
    """The composed tasks' modules (armswing.wbc.tasks.compose) go with the rest."""
    composed = numba_cache.COMPOSED_DIR
    (composed / "__pycache__").mkdir(parents=True)
    numba_cache.clear_if_sources_changed()
    module = composed / "evaluate_tasks_0123.py"
    module.write_text("def evaluate_tasks(): pass\n")
    cached = composed / "__pycache__" / "evaluate_tasks_0123.evaluate_tasks-2.py311.nbi"
    cached.write_bytes(b"compiled")
    assert module not in numba_cache.source_files()  # a cache is not a source
    assert not numba_cache.clear_if_sources_changed()
    assert module.exists() and cached.exists()
    (package / "wbc" / "rows.py").write_text("def rows(): return 2\n")
    assert numba_cache.clear_if_sources_changed()
    assert not module.exists() and not cached.exists()


def test_the_real_sources_cover_every_cached_function() -> None:
    """Every module with a numba ``cache=True`` function is among the hashed sources."""
    hashed = {p.resolve() for p in numba_cache.source_files()}
    for path in numba_cache.PACKAGE.rglob("*.py"):
        if "cache=True" in path.read_text(encoding="utf-8") and path.name != "numba_cache.py":
            assert path.resolve() in hashed, path
