"""Outputs never lose data: foreign directories refused, writes atomic, OS errors one line."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from armswing.cli import main
from armswing.errors import OutputError
from armswing.outputs import atomic_directory, check_writable
from armswing.robot.robot import Robot
from replay_runs import purple_replay_run


def _directory_holding(path: Path, name: str, text: str) -> Path:
    """A directory with one file the command did not write (the user's own)."""
    path.mkdir()
    (path / name).write_text(text)
    return path


def test_jump_refuses_a_directory_with_a_foreign_file_and_leaves_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _directory_holding(tmp_path / "run", "notes.txt", "my notes")
    assert main(["jump", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"armswing: error: --out '{out}' holds 1 entry that armswing jump did not write "
        "(notes.txt); give an empty or new directory, or --force to replace it"
    ]
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert (out / "notes.txt").read_text() == "my notes"


def test_plan_on_an_unwritable_path_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    out = blocker / "plan"  # a directory inside a file cannot be made
    assert main(["plan", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("armswing: error: cannot write to ")
    assert "choose a writable --out directory" in err[0]


PSEUDO_OUT = "/proc/armswing-out"  # /proc refuses mkdir, even to root
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if a command plans, compiles or simulates anything."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("work was done although --out could not be written")

    for target in (
        "armswing.experiment.runner.make_run",
        "armswing.experiment.runner.run_config_to_dir",
        "armswing.cli.plan.planner_named",
        "armswing.wbc.warmup.ensure_compiled",
        "armswing.sweep.engine.sweep_record",
    ):
        monkeypatch.setattr(target, refuse)


@pytest.mark.parametrize(
    "argv",
    [
        ["jump", "--quiet"],
        ["hop", "--quiet"],
        ["plan"],
        ["compare", "--quiet"],
        ["sweep", str(REPO / "studies" / "arm_swing_effect.toml"), "--quiet"],
    ],
    ids=lambda argv: argv[0],
)
def test_an_out_that_cannot_be_written_is_refused_before_any_work(
    argv: list[str], no_work: None, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "--out", PSEUDO_OUT]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"armswing: error: cannot write to '{PSEUDO_OUT}': '/proc' refuses new entries "
        "(No such file or directory); choose a writable --out directory"
    ]


def test_render_into_a_run_directory_that_cannot_be_written_is_refused_before_rendering(
    tmp_path: Path,
    purple: Robot,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    run_dir = purple_replay_run(tmp_path / "run", purple)

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("rendered although the run directory could not be written")

    def read_only(*args: object, **kwargs: object) -> str:
        raise PermissionError(13, "Permission denied")  # what a read-only DIR gives non-root

    monkeypatch.setattr("armswing.render.render_filmstrip", refuse)
    monkeypatch.setattr("armswing.render.render_video", refuse)
    monkeypatch.setattr("armswing.outputs.tempfile.mkdtemp", read_only)
    assert main(["render", str(run_dir)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"armswing: error: cannot write to '{run_dir}': '{run_dir}' refuses new entries "
        "(Permission denied); choose a writable --out directory"
    ]


def test_a_file_above_the_out_directory_is_named(tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("x")
    out = tmp_path / "a_file" / "run"
    with pytest.raises(OutputError) as error:
        check_writable(out)
    assert str(error.value) == (
        f"cannot write to '{out}': '{tmp_path / 'a_file'}' is a file, not a folder; choose a "
        "writable --out directory"
    )


def test_the_writability_probe_leaves_nothing_behind(tmp_path: Path) -> None:
    check_writable(tmp_path / "new" / "run")
    check_writable(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_plan_refuses_a_foreign_directory_unless_forced(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = _directory_holding(tmp_path / "plan", "draft.md", "keep")
    assert main(["plan", "--out", str(out)]) == 2
    assert "armswing plan did not write (draft.md)" in capsys.readouterr().err
    assert main(["plan", "--out", str(out), "--force"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png"]
    # a plan directory is the plan command's own: planning again replaces it
    assert main(["plan", "--out", str(out), "--arms", "off"]) == 0


KILLED_WRITER = """
import os, signal, sys
from pathlib import Path
from armswing.errors import OutputError
from armswing.outputs import atomic_directory, check_writable
from armswing.robot.robot import Robot

final = Path(sys.argv[1])
with atomic_directory(final) as tmp:
    (tmp / "log.parquet").write_text("new log, half written")
    os.kill(os.getpid(), signal.SIGKILL)  # the process dies before run.json is written
    (tmp / "run.json").write_text("never")
"""


def test_a_run_killed_mid_write_leaves_the_old_directory_whole(tmp_path: Path) -> None:
    final = tmp_path / "run"
    with atomic_directory(final) as tmp:
        (tmp / "log.parquet").write_text("old log")
        (tmp / "run.json").write_text("old meta")
    script = tmp_path / "killed.py"
    script.write_text(textwrap.dedent(KILLED_WRITER))
    done = subprocess.run([sys.executable, str(script), str(final)], check=False)
    assert done.returncode == -9  # SIGKILL
    assert sorted(p.name for p in final.iterdir()) == ["log.parquet", "run.json"]
    assert (final / "log.parquet").read_text() == "old log"
    assert (final / "run.json").read_text() == "old meta"
    # what the killed run left is a hidden sibling, never the run directory itself
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in ("run", "killed.py")]
    assert leftovers and all(name.startswith(".run.") for name in leftovers)


def test_an_atomic_directory_gets_the_users_umask(tmp_path: Path) -> None:
    import os

    old = os.umask(0o022)
    try:
        with atomic_directory(tmp_path / "out") as tmp:
            (tmp / "f").write_text("x")
    finally:
        os.umask(old)
    assert (tmp_path / "out").stat().st_mode & 0o777 == 0o755
