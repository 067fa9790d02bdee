"""Output directories that never lose data.

Every command that writes a directory (``jump``, ``hop``, ``plan``, ``compare``,
``sweep``) first calls :func:`check_output_dir`: a directory that exists and holds
anything that is not one of that command's own outputs is refused (one line, exit code 2)
unless ``force``, so a notes file a user keeps there is never deleted; and one that could
not be written is refused before anything is computed (:func:`check_writable`; ``render``
calls it on the run directory). The writing itself goes through
:func:`atomic_directory` (a temporary sibling renamed into place), so an interrupted run
leaves the old directory or the new one, never a half. Directories are created with the
user's umask.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from fnmatch import fnmatch
from pathlib import Path

from armswing.errors import OutputError

__all__ = [
    "OutputError",
    "add_force_argument",
    "atomic_directory",
    "check_output_dir",
    "check_writable",
    "writable_error",
]


def add_force_argument(parser: argparse.ArgumentParser, command: str) -> None:
    """The ``--force`` option of a command that writes an ``--out`` directory."""
    parser.add_argument(
        "--force",
        action="store_true",
        help=f"replace --out even if it holds files {command} did not write (they are lost)",
    )


def check_output_dir(
    path: Path, command: str, own_entries: Collection[str], force: bool = False
) -> None:
    """Refuse ``path`` if it holds entries that ``command`` did not write.

    Args:
        path: The ``--out`` directory.
        command: The command's name, for the message.
        own_entries: The names (or glob patterns) of the files and folders the command
            writes there.
        force: Accept any directory (its foreign entries may then be lost).

    Raises:
        OutputError: ``path`` is a file, could not be written (:func:`check_writable`), or
            is a non-empty directory with foreign entries.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(
            f"--out '{path}' is a file; expected a directory to write the {command} into"
        )
    _check_out_writable(path)
    if force or not path.is_dir():
        return
    foreign = sorted(
        e.name
        for e in path.iterdir()
        if not e.name.startswith(".") and not any(fnmatch(e.name, own) for own in own_entries)
    )
    if foreign:
        shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
        raise OutputError(
            f"--out '{path}' holds {len(foreign)} entr{'y' if len(foreign) == 1 else 'ies'} "
            f"that armswing {command} did not write ({shown}); give an empty or new directory, "
            "or --force to replace it"
        )


def check_writable(path: Path) -> None:
    """Refuse a directory that could not be written, before anything is computed.

    A probe directory is created (and removed) in ``path``, or in the nearest existing
    folder above it when it does not exist yet (where its making begins). A read-only or
    pseudo file system (``/proc``), a missing permission or a file in the way fails it.

    Raises:
        OutputError: one line naming ``path``, the folder that refused and why.
    """
    path = Path(path)
    _probe(_nearest_existing(path.absolute()), path)


def _check_out_writable(path: Path) -> None:
    """``--out`` can be written: its parent (where :func:`atomic_directory` makes a
    temporary sibling, the missing parents first) and, if it exists, the directory itself
    (where ``sweep`` writes)."""
    _probe(_nearest_existing(path.absolute().parent), path)
    if path.is_dir():
        _probe(path, path)


def _probe(folder: Path, path: Path) -> None:
    """Make and remove a directory in ``folder``; an OutputError naming ``path`` if refused."""
    if not folder.is_dir():
        raise OutputError(
            f"cannot write to '{path}': '{folder}' is a file, not a folder; choose a "
            "writable --out directory"
        )
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".armswing-probe.", dir=folder))
    except OSError as e:
        reason = e.strerror or type(e).__name__
        raise OutputError(
            f"cannot write to '{path}': '{folder}' refuses new entries ({reason}); "
            "choose a writable --out directory"
        ) from None


def _nearest_existing(path: Path) -> Path:
    """``path`` or the nearest of its parents that exists."""
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _make_dirs(path: Path) -> None:
    """``mkdir -p`` with the user's umask (what ``Path.mkdir`` does), as an OutputError."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(writable_error(path, e)) from None


def writable_error(path: Path, error: OSError) -> str:
    """One line for an OSError on an output path."""
    reason = error.strerror or type(error).__name__
    where = error.filename if error.filename else path
    return f"cannot write to '{where}': {reason}; choose a writable --out directory"


@contextmanager
def atomic_directory(final: Path) -> Iterator[Path]:
    """Write into a temporary sibling directory; on success it replaces ``final`` whole.

    On an exception the temporary directory is removed and ``final`` is left as it was,
    so no half-written output remains. An OSError (no permission, disk full, ...) is
    raised as an :class:`OutputError` with one line.
    """
    final = Path(final)
    _make_dirs(final.parent)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=final.parent))
        # mkdtemp makes 0o700; give the directory the mode a plain mkdir would have
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
    except OSError as e:
        raise OutputError(writable_error(final, e)) from None
    try:
        yield tmp
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(writable_error(final, e)) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    try:
        if final.exists():
            old = final.with_name(f".{final.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(final, old)
            os.replace(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, final)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(writable_error(final, e)) from None
