"""The repository's tracked files: none is a build product or over :data:`MAX_FILE_BYTES`.

A fresh clone is every user's first download, so a generated file committed by accident
(a solver's generated C source of 91 MB once was) costs each of them. The check reads the
index of the checkout the tests run in (``git ls-files``), so it sees what a commit of
this tree would hold.
"""

from __future__ import annotations

import fnmatch
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAX_FILE_BYTES = 2 * 1024 * 1024
"""The largest tracked file allowed [bytes]: the biggest legitimate ones (reference
metrics, figures) are under 0.3 MB."""
GENERATED = ("jit_tmp*", "tmp_casadi_*", "*.o", "*.so", "*.pyc")
"""Names of build products: CasADi's JIT sources and objects, compiled modules."""


def tracked_files(root: Path) -> list[Path]:
    """The files ``git`` tracks under ``root`` (paths relative to it)."""
    done = subprocess.run(
        ["git", "-C", str(root), "ls-files", "-z"], capture_output=True, check=True
    )
    return [Path(name) for name in done.stdout.decode().split("\0") if name]


def oversized(root: Path, files: list[Path], limit: int) -> list[str]:
    """Each of ``files`` over ``limit`` bytes, as ``"path (N bytes)"``."""
    sizes = {f: (root / f).stat().st_size for f in files if (root / f).is_file()}
    return [f"{f} ({n} bytes)" for f, n in sizes.items() if n > limit]


def generated(files: list[Path]) -> list[str]:
    """Each of ``files`` whose name is a build product's (:data:`GENERATED`)."""
    return [str(f) for f in files if any(fnmatch.fnmatch(f.name, p) for p in GENERATED)]


@pytest.fixture(scope="module")
def files() -> list[Path]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.fail("the repository checks need git and a git checkout (a clone of armswing)")
    return tracked_files(ROOT)


def test_no_tracked_file_is_over_the_size_limit(files: list[Path]) -> None:
    assert len(files) > 100  # the index was read
    assert oversized(ROOT, files, MAX_FILE_BYTES) == []


def test_no_tracked_file_is_a_build_product(files: list[Path]) -> None:
    assert generated(files) == []


def test_the_checks_find_a_planted_file(tmp_path: Path) -> None:
    """A planted big file and a JIT source are found (the checks can fail)."""
    (tmp_path / "jit_tmpAb12.c").write_bytes(b"x" * 10)
    (tmp_path / "big.bin").write_bytes(b"x" * 2048)
    planted = [Path("jit_tmpAb12.c"), Path("big.bin")]
    assert oversized(tmp_path, planted, 1024) == ["big.bin (2048 bytes)"]
    assert generated(planted) == ["jit_tmpAb12.c"]
