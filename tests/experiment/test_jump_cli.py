"""``armswing jump`` and ``armswing replay`` in-process: files, summary, video, bad input.

One ``jump --video`` run is shared by the module (``cli_run``); the bad-input tests stop
before anything is simulated.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from armswing import cli
from armswing.cli.jump import (
    check_out_dir,
    config_from_args,
    replan_text,
    series_lines,
    summary_line,
)
from armswing.cli.render import video_name
from armswing.cli.replay import floor_heights_m
from armswing.experiment.progress import BAR_WIDTH_CHARS, ProgressBar, format_bar
from armswing.robot.robot import Robot
from replay_runs import purple_replay_run

MIN_PIXEL_STD = 20.0  # a blank (one-colour) image has 0; a rendered scene ~40
MIN_MEAN_ABS_DIFF = 1.0  # mean |difference| [0..255] between frames of a moving robot
RESULT_KEYS = ("height_m", "distance_m", "time_to_rest_s", "fell", "phase_switch_times_s")
SWITCHES = ("crouch", "jumping", "flight", "landing", "rest")
DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")


@dataclass(frozen=True)
class CliRun:
    out: Path
    code: int
    stdout: str
    stderr: str


def call_cli(argv: list[str]) -> CliRun:
    """``armswing.cli.main(argv)`` with its stdout and stderr captured."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return CliRun(Path(), code, out.getvalue(), err.getvalue())


def error_lines(run: CliRun) -> list[str]:
    """The ``armswing: error:`` lines of a run's stderr (warnings of the WBC excluded)."""
    return [line for line in run.stderr.splitlines() if line.startswith("armswing: error:")]


pytestmark = pytest.mark.xdist_group("jump_cli")  # one worker builds the module's run


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory: pytest.TempPathFactory) -> CliRun:
    out = tmp_path_factory.mktemp("cli") / "nas"
    argv = ["jump", "--arms", "off", "--height", "0.15", "--distance", "0.1"]
    result = call_cli([*argv, "--out", str(out), "--video", "--quiet"])
    return CliRun(out, result.code, result.stdout, result.stderr)


@pytest.fixture
def no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in DISPLAY_VARIABLES:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make any attempt to build a jump run fail the test."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("a jump was simulated although the input was refused")

    monkeypatch.setattr("armswing.experiment.runner.JumpRun", refuse)


def decode_video(path: Path) -> list[np.ndarray]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    return [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


# ------------------------------------------------------------------------ jump, end to end
def test_jump_writes_the_run_directory(cli_run: CliRun) -> None:
    assert cli_run.code == 0, cli_run.stderr
    names = sorted(p.name for p in cli_run.out.iterdir())
    assert names == ["filmstrip.png", "jump.mp4", "log.parquet", "run.json", "timing.json"]
    assert [p.name for p in cli_run.out.parent.iterdir()] == ["nas"]  # no temporary left


def test_run_json_holds_config_and_result(cli_run: CliRun) -> None:
    meta = json.loads((cli_run.out / "run.json").read_text())
    assert meta["scenario"] == "NAS"
    assert meta["config"]["scenario"] == "NAS"
    assert meta["config"]["height_m"] == 0.15 and meta["config"]["distance_m"] == 0.1
    result = meta["result"]
    for key in RESULT_KEYS:
        assert key in result, key
    assert isinstance(result["fell"], bool)
    assert math.isfinite(result["height_m"]) and math.isfinite(result["distance_m"])
    switches = result["phase_switch_times_s"]
    assert sorted(switches) == sorted(SWITCHES)
    times = [switches[name] for name in SWITCHES if switches[name] is not None]
    assert times == sorted(times) and len(times) >= 3


def test_summary_is_one_line_with_the_result(cli_run: CliRun) -> None:
    lines = cli_run.stdout.splitlines()
    assert len(lines) == 1
    meta = json.loads((cli_run.out / "run.json").read_text())
    timing = json.loads((cli_run.out / "timing.json").read_text())
    result = meta["result"]
    line = lines[0]
    assert line.startswith("NAS jump: ")
    assert f"height {result['height_m']:.4f} m" in line
    assert f"distance {result['distance_m']:.4f} m" in line
    assert f"real-time factor {timing['real_time_factor']:.2f}" in line
    assert f"fell {'yes' if result['fell'] else 'no'}" in line
    assert str(cli_run.out) in line


def test_quiet_draws_no_progress_bar(cli_run: CliRun) -> None:
    assert "[#" not in cli_run.stderr and "\r" not in cli_run.stderr


def test_video_decodes_and_is_not_blank(cli_run: CliRun) -> None:
    frames = decode_video(cli_run.out / "jump.mp4")
    meta = json.loads((cli_run.out / "run.json").read_text())
    assert len(frames) >= 30 * meta["result"]["simulated_s"] - 1  # at least ~30 fps
    assert min(float(f.std()) for f in frames) > MIN_PIXEL_STD
    first, middle = frames[0].astype(float), frames[len(frames) // 2].astype(float)
    assert np.abs(first - middle).mean() > MIN_MEAN_ABS_DIFF


def test_filmstrip_is_not_blank(cli_run: CliRun) -> None:
    image = np.asarray(Image.open(cli_run.out / "filmstrip.png").convert("RGB")).astype(float)
    assert image.shape[1] > image.shape[0] > 100  # a strip of panels, wider than tall
    assert float(image.std()) > MIN_PIXEL_STD


# -------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--height", "-0.1"], "jump height must be > 0 m, got -0.1"),
        (["--height", "nan"], "field 'height_m' must be a finite number, got nan"),
        (["--distance", "inf"], "field 'distance_m' must be a finite number, got inf"),
        (["--push-at", "landing"], "perturbation.push.at must be 'none', one of"),
        (["--ground-height", "inf"], "field 'ground_height_m' must be a finite number, got inf"),
        (["--config", "missing.toml"], "jump config 'missing.toml' does not exist"),
    ],
)
def test_bad_input_gives_one_line_exit_2_and_no_directory(
    options: list[str], message: str, tmp_path: Path, no_simulation: None
) -> None:
    out = tmp_path / "run"
    result = call_cli(["jump", *options, "--out", str(out)])
    assert result.code == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("armswing: error: ")
    assert message in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_out_that_is_a_file_is_refused(tmp_path: Path, no_simulation: None) -> None:
    out = tmp_path / "run"
    out.write_text("not a directory")
    result = call_cli(["jump", "--out", str(out)])
    assert result.code == 2
    assert result.stderr == (
        f"armswing: error: --out '{out}' is a file; expected a directory to write the jump into\n"
    )
    assert out.read_text() == "not a directory"


def test_viewer_without_display_is_refused_before_simulating(
    tmp_path: Path, no_display: None, no_simulation: None
) -> None:
    out = tmp_path / "run"
    result = call_cli(["jump", "--viewer", "--out", str(out)])
    assert result.code == 2
    assert result.stderr.splitlines() == [
        "armswing: error: --viewer needs a display, but neither DISPLAY nor WAYLAND_DISPLAY "
        "is set; use --video for a headless recording instead"
    ]
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------- config precedence
def test_toml_first_then_command_line(tmp_path: Path) -> None:
    toml = tmp_path / "jump.toml"
    toml.write_text('[jump]\nscenario = "NAS"\nheight_m = 0.12\nground_height_m = 0.01\n')
    parser = cli.build_parser()
    args = parser.parse_args(["jump", "--config", str(toml), "--height", "0.14", "--out", "x"])
    config = config_from_args(args)
    assert (config.scenario, config.height_m, config.ground_height_m) == ("NAS", 0.14, 0.01)
    assert config.distance_m == 0.10  # neither file nor option: the default
    args = parser.parse_args(["jump", "--config", str(toml), "--arms", "on", "--out", "x"])
    assert config_from_args(args).scenario == "AS"
    assert config_from_args(args).height_m == 0.12
    args = parser.parse_args(["jump", "--arms", "off", "--ground-height", "-0.02", "--out", "x"])
    config = config_from_args(args)
    assert (config.scenario, config.height_m, config.ground_height_m) == ("NAS", 0.15, -0.02)
    args = parser.parse_args(["jump", "--landing-step", "0.04", "--out", "x"])
    assert config_from_args(args).landing_step_m == 0.04


def replan_record(wall_s: float, status: str = "ok") -> dict[str, object]:
    return {"wall_s": wall_s, "budget_s": 0.24, "status": status, "within_budget": wall_s <= 0.24}


@pytest.mark.parametrize(
    ("record", "mode", "text"),
    [
        (replan_record(0.1), "deterministic", "replan 100 ms of 240 ms (ok)"),
        (replan_record(0.1), "realtime", "replan 100 ms of 240 ms (ok)"),
        (
            replan_record(0.473),
            "deterministic",
            "replan 473 ms of 240 ms: over budget (not enforced: deterministic mode)",
        ),
        (
            replan_record(0.473, "over_budget"),
            "realtime",
            "replan 473 ms of 240 ms: over budget (the robot landed to rest)",
        ),
        (replan_record(0.473, "failed"), "deterministic", "replan 473 ms of 240 ms (failed)"),
    ],
)
def test_replan_text_says_when_a_replan_is_over_its_budget(
    record: dict[str, object], mode: str, text: str
) -> None:
    assert replan_text(record, mode) == text


def test_series_lines_take_the_replan_mode_from_the_config() -> None:
    jump = {
        "jump": 1,
        "height_m": 0.15,
        "target_height_m": 0.15,
        "distance_m": 0.1,
        "target_distance_m": 0.1,
        "hdma_m_per_s": 0.0,
        "replan": replan_record(0.473),
    }
    meta = {
        "config": {"replan_mode": "deterministic"},
        "series": {"jumps": [jump], "fallback": False},
    }
    assert series_lines(meta)[0].endswith(
        ", replan 473 ms of 240 ms: over budget (not enforced: deterministic mode)"
    )


def test_summary_line_of_a_run_that_did_not_come_to_rest() -> None:
    meta = {
        "scenario": "AS",
        "result": {
            "height_m": 0.1234567,
            "distance_m": 0.05,
            "time_to_rest_s": None,
            "fell": True,
            "end": "fell",
            "real_time_factor": 1.5,
        },
    }
    assert summary_line(meta, Path("out")) == (
        "AS jump: height 0.1235 m, distance 0.0500 m, not at rest, fell yes (end: fell), "
        "status fell, real-time factor 1.50 -> out"
    )


# ----------------------------------------------------------------------------- replay
def test_replay_without_display_points_to_the_browser(
    tmp_path: Path, purple: Robot, no_display: None
) -> None:
    run_dir = purple_replay_run(tmp_path / "run", purple)
    result = call_cli(["replay", str(run_dir)])
    assert result.code == 2
    assert result.stderr.splitlines() == [
        "armswing: error: replay needs a display, but neither DISPLAY nor WAYLAND_DISPLAY is "
        f"set; play it in the browser with 'armswing replay {run_dir} --web' instead"
    ]


def test_replay_of_a_missing_directory(tmp_path: Path) -> None:
    result = call_cli(["replay", str(tmp_path / "none")])
    assert result.code == 2
    assert len(error_lines(result)) == 1
    assert "no such run directory" in result.stderr


def test_replay_floor_rises_by_the_landing_step_at_take_off() -> None:
    times_s = np.array([0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(
        floor_heights_m(times_s, 0.01, 0.02, 0.2), [0.01, 0.01, 0.03, 0.03]
    )
    np.testing.assert_array_equal(floor_heights_m(times_s, 0.0, 0.02, None), np.zeros(4))


@pytest.mark.parametrize("speed", ["0", "-1", "nan"])
def test_replay_speed_must_be_positive(speed: str, cli_run: CliRun) -> None:
    result = call_cli(["replay", str(cli_run.out), "--speed", speed])
    assert result.code == 2
    assert result.stderr.splitlines() == [
        f"armswing: error: --speed must be a positive finite number, got {float(speed)}"
    ]


# ------------------------------------------------------------------------- progress bar
class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_text() -> None:
    half = format_bar("jump AS", 1.0, 2.0, "jumping")
    assert half.startswith("jump AS [" + "#" * (BAR_WIDTH_CHARS // 2) + ".")
    assert " 1.00 / 2.00 s  jumping" in half
    assert format_bar("x", 5.0, 2.0, "landing").count("#") == BAR_WIDTH_CHARS  # clipped
    assert format_bar("x", 0.0, 2.0, "stand").count("#") == 0


def test_progress_bar_draws_on_a_terminal_only() -> None:
    terminal = FakeTerminal()
    bar = ProgressBar("jump NAS", stream=terminal)
    bar(0.5, 2.0, "crouch")
    bar(1.0, 2.0, "jumping")
    bar.close()
    text = terminal.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n")
    assert text.split("\r")[-1].rstrip() == format_bar("jump NAS", 1.0, 2.0, "jumping").rstrip()
    for stream, quiet in ((io.StringIO(), False), (FakeTerminal(), True)):
        silent = ProgressBar("jump AS", stream=stream, quiet=quiet)
        silent(1.0, 2.0, "flight")
        silent.close()
        assert stream.getvalue() == ""


# ------------------------------------------------------------------------ render, help, quiet
def test_render_makes_the_video_and_filmstrip_from_the_log_alone(
    cli_run: CliRun, tmp_path: Path, no_simulation: None
) -> None:
    import shutil

    run_dir = tmp_path / "copy"
    run_dir.mkdir()
    for name in ("log.parquet", "run.json"):
        shutil.copy(cli_run.out / name, run_dir / name)
    result = call_cli(["render", str(run_dir), "--slowmo", "2", "--quiet"])
    assert result.code == 0, result.stderr
    assert result.stdout == ""
    assert sorted(p.name for p in run_dir.iterdir()) == [
        "filmstrip.png",
        "jump_slowmo2.mp4",
        "log.parquet",
        "run.json",
    ]
    original = decode_video(cli_run.out / "jump.mp4")
    slow = decode_video(run_dir / "jump_slowmo2.mp4")
    assert abs(len(slow) - 2 * len(original)) <= 2  # twice as long at the same frame rate
    a = np.asarray(Image.open(cli_run.out / "filmstrip.png"))
    b = np.asarray(Image.open(run_dir / "filmstrip.png"))
    assert a.shape == b.shape and np.abs(a.astype(int) - b.astype(int)).mean() < 2.0


def test_render_slowmo_keeps_the_real_time_video(
    tmp_path: Path, purple: Robot, no_simulation: None
) -> None:
    run_dir = purple_replay_run(tmp_path / "run", purple)
    real_time = b"the real-time video of an earlier render"
    (run_dir / "jump.mp4").write_bytes(real_time)
    result = call_cli(["render", str(run_dir), "--slowmo", "2.5"])
    assert result.code == 0, result.stderr
    assert result.stdout == (
        f"wrote {run_dir / 'filmstrip.png'} and {run_dir / 'jump_slowmo2.5.mp4'}\n"
    )
    assert (run_dir / "jump.mp4").read_bytes() == real_time
    assert len(decode_video(run_dir / "jump_slowmo2.5.mp4")) > 0
    check_out_dir(run_dir)  # a run directory with a slow-motion video is still jump's own


@pytest.mark.parametrize(
    ("slowmo", "name"),
    [(1.0, "jump.mp4"), (4.0, "jump_slowmo4.mp4"), (2.5, "jump_slowmo2.5.mp4")],
)
def test_render_video_name(slowmo: float, name: str) -> None:
    assert video_name(slowmo) == name


def test_render_refuses_a_slowmo_below_one(tmp_path: Path) -> None:
    result = call_cli(["render", str(tmp_path), "--slowmo", "0.5"])
    assert result.code == 2
    assert "--slowmo must be a finite number >= 1, got 0.5" in result.stderr


@pytest.mark.parametrize("command", ["plan", "jump", "replay", "render", "compare"])
def test_every_help_shows_defaults_and_an_example(command: str) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as done:
        cli.main([command, "--help"])
    assert done.value.code == 0
    assert f"example: armswing {command} " in out.getvalue()
    assert "default" in out.getvalue()


def test_compile_notice_names_what_it_does_and_how_long(monkeypatch: pytest.MonkeyPatch) -> None:
    from armswing.wbc import warmup

    monkeypatch.setattr(warmup, "kernels_cached", lambda: False)
    done = warmup.WarmUp(24.6, compiled=("m.evaluate_tasks",))
    monkeypatch.setattr(warmup, "timed_warm_up", lambda: done)
    lines: list[str] = []
    assert warmup.ensure_compiled(lines.append) == 24.6
    assert lines == [
        "armswing: compiling the controller's kernels (once, about a minute) ...",
        "armswing: compiled the controller's kernels in 24.6 s (cached from now on)",
    ]


def test_compile_notice_says_nothing_of_a_load_and_names_what_is_not_cached(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from armswing.wbc import warmup

    monkeypatch.setattr(warmup, "kernels_cached", lambda: True)
    monkeypatch.setattr(warmup, "timed_warm_up", lambda: warmup.WarmUp(4.0))
    lines: list[str] = []
    warmup.ensure_compiled(lines.append)
    assert lines == []  # loaded from the cache, however long it took: nothing to tell
    uncached = warmup.WarmUp(3.2, compiled=("m.f", "m.g"), uncached=("m.g",))
    assert warmup.compile_notice(uncached) == (
        "armswing: compiled the controller's kernels in 3.2 s "
        "(not cached, compiled in every process: m.g)"
    )


def test_perturbation_flags_set_the_config_over_the_file(tmp_path: Path) -> None:
    toml = tmp_path / "jump.toml"
    toml.write_text(
        "[perturbation]\nmass_scale = 1.2\nfriction = 0.6\n[perturbation.noise]\nseed = 4\n"
    )
    parser = cli.build_parser()
    argv = [
        "jump", "--config", str(toml), "--out", "x",
        "--arm-mass-scale", "2", "--mass-scale", "1.1", "--sim-friction", "0.5",
        "--delay-ticks", "3", "--noise-q", "0.001", "--noise-seed", "7",
        "--push-at", "touchdown", "--push-impulse", "5", "--push-duration", "0.04",
        "--push-direction", "0,1,0", "--push-offset", "0.01",
    ]  # fmt: skip
    config = config_from_args(parser.parse_args(argv))
    p = config.perturbation
    assert config.arm_mass_scale == 2.0
    assert (p.model.mass_scale, p.model.friction, p.delay_ticks) == (1.1, 0.5, 3)
    assert (p.noise.joint_position_rad, p.noise.seed) == (0.001, 7)
    assert (p.push.at, p.push.impulse_n_s, p.push.duration_s) == ("touchdown", 5.0, 0.04)
    assert (p.push.direction, p.push.offset_s) == ((0.0, 1.0, 0.0), 0.01)
    # A time in seconds for --push-at; what the command line leaves alone keeps the file's.
    args = parser.parse_args(["jump", "--config", str(toml), "--out", "x", "--push-at", "1.5"])
    config = config_from_args(args)
    assert config.perturbation.push.at == 1.5
    assert (config.perturbation.model.mass_scale, config.perturbation.noise.seed) == (1.2, 4)
    with pytest.raises(SystemExit):
        parser.parse_args(["jump", "--out", "x", "--push-direction", "1,0"])


def test_hop_sets_the_series_and_refuses_a_bad_count(tmp_path: Path, capsys) -> None:
    parser = cli.build_parser()
    args = parser.parse_args(["hop", "--count", "4", "--replan", "realtime", "--out", "x"])
    config = config_from_args(args)
    assert config.targets() == ((0.15, 0.1),) * 4 and config.replan_mode == "realtime"
    assert cli.main(["hop", "--count", "0", "--out", str(tmp_path / "never")]) == 2
    assert "--count must be >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "never").exists()
