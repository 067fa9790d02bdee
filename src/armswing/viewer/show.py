"""``armswing robot show`` (a robot in its postures) and ``armswing replay --web`` (a
logged run played), each served or saved as a screenshot."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from armswing.robot.robot import Robot

if TYPE_CHECKING:
    pass

from armswing.viewer.scene import Markers, RobotScene, ShowError, posture_order
from armswing.viewer.screenshot import save_screenshot
from armswing.viewer.server import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    _stopping,
    serve_until_interrupted,
    server_url,
    start_server,
    stop_server,
)

PLAY_FRAME_S = 1.0 / 30.0  # wall-clock period of the replay's frames [s]


# ------------------------------------------------------------------- robot show
def show_robot(
    robot: Robot,
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    screenshot: Path | None = None,
    posture: str | None = None,
) -> None:
    """``armswing robot show``: the robot in its postures; serve, or save ``screenshot``."""
    from armswing.robot.mujoco_model import build_mujoco_model

    names = posture_order(robot.posture_names())
    first = posture if posture is not None else names[0]
    if first not in names:
        raise ShowError(f"no posture '{first}' in {robot.config.source_path}; postures are {names}")
    model, imap = build_mujoco_model(robot, floor=False)
    server = start_server(host, port, label=f"armswing: {robot.config.name}")
    with _stopping(server):
        scene = RobotScene(server, robot, model, imap)
        gui = server.gui
        gui.add_markdown(f"**{robot.config.name}**: `{robot.config.source_path.name}`")
        dropdown = gui.add_dropdown("posture", options=names, initial_value=first)
        info = gui.add_markdown("")

        def apply(_: object = None) -> None:
            markers = scene.set_configuration(robot.posture(str(dropdown.value)))
            info.content = _posture_text(markers)

        dropdown.on_update(apply)
        apply()
        scene.add_view_controls()
        scene.look_at((0.0, 0.0, 0.5 * scene.size_m))
        if screenshot is not None:
            save_screenshot(server, screenshot)
            stop_server(server)
            print(f"screenshot: {screenshot}")
            return
    serve_until_interrupted(server, f"robot show {robot.config.name}")


def _posture_text(markers: Markers) -> str:
    com = markers.com_m
    feet = markers.foot_position_m
    return (
        f"CoM ({com[0]:.3f}, {com[1]:.3f}, {com[2]:.3f}) m; "
        f"feet {abs(feet[0][1] - feet[1][1]):.3f} m apart; "
        f"torso at z = {markers.torso_position_m[2]:.3f} m"
    )


# ------------------------------------------------------------------ replay --web
@dataclass(frozen=True)
class ReplayFrames:
    """A logged run to play: Pinocchio ``q`` (n, nq), ``times_s`` (n,), the floor height
    (n,) [m] and the phase name (n,) per tick."""

    q: np.ndarray
    times_s: np.ndarray
    floor_m: np.ndarray
    phases: Sequence[str]


def frame_index(times_s: np.ndarray, t_s: float) -> int:
    """The last tick at or before ``t_s`` (the first one before the log starts)."""
    i = int(np.searchsorted(times_s, t_s + 1e-9, side="right")) - 1
    return min(max(i, 0), len(times_s) - 1)


def show_replay(
    robot: Robot,
    frames: ReplayFrames,
    title: str,
    speed: float = 1.0,
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    screenshot: Path | None = None,
    at_s: float | None = None,
) -> None:
    """``armswing replay --web``: play ``frames`` in the browser; serve, or save
    ``screenshot`` of the tick at ``at_s`` (default: the first)."""
    from armswing.robot.mujoco_model import build_mujoco_model

    times_s = np.asarray(frames.times_s, dtype=float)
    if len(times_s) == 0:
        raise ShowError("the log has no ticks to replay")
    model, imap = build_mujoco_model(robot, floor=False)
    server = start_server(host, port, label=f"armswing: {title}")
    with _stopping(server):
        scene = RobotScene(server, robot, model, imap)
        gui = server.gui
        gui.add_markdown(f"**{title}**")
        t0, t1 = float(times_s[0]), float(times_s[-1])
        step = float(np.median(np.diff(times_s))) if len(times_s) > 1 else 1.0
        start = t0 if at_s is None else min(max(at_s, t0), t1)
        slider: Any = gui.add_slider(
            "time [s]", min=t0, max=max(t1, t0 + step), step=step, initial_value=start
        )
        play = gui.add_button("Play")
        speed_input = gui.add_number("speed", initial_value=float(speed), min=0.01, step=0.05)
        info = gui.add_markdown("")
        state = {"playing": False}

        def show(_: object = None) -> None:
            i = frame_index(times_s, float(slider.value))
            markers = scene.set_configuration(frames.q[i], float(frames.floor_m[i]))
            info.content = f"t = {times_s[i]:.3f} s, phase {frames.phases[i]}; " + _posture_text(
                markers
            )

        def toggle(_: object) -> None:
            state["playing"] = not state["playing"]
            if state["playing"] and float(slider.value) >= t1:
                slider.value = t0
            play.label = "Pause" if state["playing"] else "Play"

        slider.on_update(show)
        play.on_click(toggle)
        show()
        scene.add_view_controls()
        middle = 0.5 * (frames.q[0, 0] + frames.q[-1, 0])
        scene.look_at((float(middle), 0.0, 0.5 * scene.size_m + float(frames.floor_m[0])))
        if screenshot is not None:
            save_screenshot(server, screenshot)
            stop_server(server)
            print(f"screenshot: {screenshot}")
            return
    print(f"replay {title}: {server_url(server)} (Ctrl-C to stop)", flush=True)
    try:
        last = time.perf_counter()
        while True:
            time.sleep(PLAY_FRAME_S)
            now = time.perf_counter()
            if state["playing"]:
                speed_now = float(speed_input.value)
                if not math.isfinite(speed_now) or speed_now <= 0.0:
                    speed_now = 1.0
                t = float(slider.value) + (now - last) * speed_now
                if t >= t1:
                    t = t1
                    state["playing"] = False
                    play.label = "Play"
                slider.value = t
            last = now
    except KeyboardInterrupt:
        pass
    finally:
        stop_server(server)
