"""Keep numba's on-disk cache of armswing's compiled functions consistent with their sources.

numba checks a cached function against its own file only: a compiled function that calls
one of another file (the QP core calling a constraint's rows, a task kernel reading
``armswing.wbc.tasks.base``'s layout constants) keeps its cached code when only that other
file changes, and so would run the old code. :func:`clear_if_sources_changed` hashes every
source file the cached functions depend on and, when the hash differs from the one recorded
beside the cache, removes the cache of all of them, so the next call compiles them anew.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
SOURCES: tuple[str, ...] = (
    "wbc/tasks",
    "wbc/solvers",
    "wbc/constraints.py",
    "wbc/contacts.py",
    "wbc/state.py",
    "numba_struct.py",
    "robot/actuator.py",
    "robot/info.py",
    "sim/mujoco_backend.py",
    "sim/mujoco_kernels.py",
    "experiment/tick_log.py",
    "experiment/references.py",
    "planning/stance_sampling.py",
)
"""The sources of the cached functions and of what they call or read (the task kernels read
``wbc/tasks/base.py``'s and ``robot/info.py``'s constants), relative to the package; a
module that adds a cached function joins this list (a test checks it)."""
STAMP = PACKAGE / "wbc" / "__pycache__" / "numba-sources.sha256"
COMPOSED_DIR = PACKAGE / "wbc" / "__pycache__" / "armswing-composed"
"""Where :mod:`armswing.wbc.tasks.compose` writes its composed modules when the package can
be written (numba caches their compiled code in a ``__pycache__`` inside). Their names hold
a hash of these sources, so a stale one is never loaded; this module removes them with the
rest of the cache all the same, so that they do not pile up."""


def source_files() -> list[Path]:
    """The source files :func:`sources_hash` covers."""
    files: list[Path] = []
    for name in SOURCES:
        path = PACKAGE / name
        found = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        files.extend(f for f in found if "__pycache__" not in f.parts)
    return files


def sources_hash() -> str:
    """SHA-256 over the names and contents of the cached functions' sources."""
    digest = hashlib.sha256()
    for path in source_files():
        digest.update(str(path.relative_to(PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _remove_cache_of(path: Path) -> None:
    """Remove numba's cache files (index and data) of the functions of the file ``path``."""
    cache = path.parent / "__pycache__"
    for stale in (*cache.glob(f"{path.stem}.*.nbi"), *cache.glob(f"{path.stem}.*.nbc")):
        stale.unlink(missing_ok=True)


def clear_if_sources_changed() -> bool:
    """Remove the compiled functions' cache when their sources changed; True if it did.

    Does nothing where the package cannot be written (numba then caches elsewhere, and an
    installed package's sources do not change).
    """
    try:
        current = sources_hash()
        if STAMP.exists() and STAMP.read_text(encoding="utf-8") == current:
            return False
        for path in source_files():
            _remove_cache_of(path)
        for path in COMPOSED_DIR.glob("*.py"):
            _remove_cache_of(path)
            path.unlink(missing_ok=True)
        STAMP.parent.mkdir(exist_ok=True)
        STAMP.write_text(current, encoding="utf-8")
    except OSError:
        return False
    return True
