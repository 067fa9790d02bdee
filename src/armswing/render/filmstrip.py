"""A filmstrip of a jump's key frames side by side (the paper's Fig. 3), as one PNG.

Every panel is rendered with one fixed side-view camera (the same look-at point and
distance for all), so the robot's rise, flight and forward displacement show as
motion against the floor and the panel frame. Labels and times are drawn with
matplotlib (Agg backend, no display needed).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from armswing.errors import SimulationError
from armswing.render.camera import SagittalCamera, free_camera
from armswing.render.frames import check_motion, nearest_sample_indices
from armswing.render.offscreen import OffscreenRenderer, rendering_model
from armswing.render.video import atomic_output_path
from armswing.robot.robot import Robot

PANEL_WIDTH_PX = 320
PANEL_HEIGHT_PX = 480
LABEL_BAND_PX = 56
FILMSTRIP_DPI = 100


def filmstrip_size_px(n_panels: int) -> tuple[int, int]:
    """(width, height) [px] of the PNG :func:`render_filmstrip` writes for ``n_panels``."""
    return n_panels * PANEL_WIDTH_PX, PANEL_HEIGHT_PX + LABEL_BAND_PX


def _key_frame_order(
    key_times_s: Mapping[str, float], times_s: np.ndarray
) -> list[tuple[str, float]]:
    if not key_times_s:
        raise SimulationError("key_times_s is empty: expected at least one labelled key time")
    t0, t1 = float(times_s[0]), float(times_s[-1])
    for label, t in key_times_s.items():
        if not (np.isfinite(t) and t0 <= t <= t1):
            raise SimulationError(
                f"key time '{label}' = {t} s is outside the motion: expected within "
                f"[{t0:.3f}, {t1:.3f}] s"
            )
    return sorted(key_times_s.items(), key=lambda item: item[1])


def _render_panels(
    robot: Robot,
    qpos_frames: np.ndarray,
    times_s: np.ndarray,
    key_times: list[float],
    camera: SagittalCamera,
) -> list[np.ndarray]:
    model = rendering_model(robot)
    check_motion(qpos_frames, times_s, model)
    indices = nearest_sample_indices(times_s, np.array(key_times))
    with OffscreenRenderer(model, PANEL_WIDTH_PX, PANEL_HEIGHT_PX) as renderer:
        com_x_m = []
        for i in indices:
            renderer.set_qpos(qpos_frames[i])
            com_x_m.append(float(renderer.data.subtree_com[0][0]))
        cam = free_camera(camera, 0.5 * (min(com_x_m) + max(com_x_m)))
        panels = []
        for i in indices:
            renderer.set_qpos(qpos_frames[i])
            panels.append(renderer.render(cam))
    return panels


def _save_figure(panels: list[np.ndarray], labels: list[tuple[str, float]], path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    width_px, height_px = filmstrip_size_px(len(panels))
    fig = Figure(figsize=(width_px / FILMSTRIP_DPI, height_px / FILMSTRIP_DPI), dpi=FILMSTRIP_DPI)
    FigureCanvasAgg(fig)
    fig.patch.set_facecolor("white")
    image_frac = PANEL_HEIGHT_PX / height_px
    for k, (panel, (label, t)) in enumerate(zip(panels, labels, strict=True)):
        ax = fig.add_axes((k / len(panels), 0.0, 1.0 / len(panels), image_frac))
        ax.imshow(panel, interpolation="nearest")
        ax.set_axis_off()
        fig.text(
            (k + 0.5) / len(panels),
            image_frac + 0.5 * (1.0 - image_frac),
            f"{label}\nt = {t:.2f} s",
            ha="center",
            va="center",
            fontsize=12,
        )
    with atomic_output_path(path) as tmp:
        fig.savefig(tmp, dpi=FILMSTRIP_DPI, format="png", facecolor="white")


def render_filmstrip(
    robot: Robot,
    qpos_frames: np.ndarray,
    times_s: np.ndarray,
    key_times_s: Mapping[str, float],
    path: Path,
    camera: SagittalCamera | None = None,
) -> Path:
    """Write one PNG with the robot at each key time, side by side in time order.

    Each key time is shown by the sample nearest to it; panels are
    ``PANEL_WIDTH_PX x PANEL_HEIGHT_PX`` under a band with the label and the time, so
    the PNG is :func:`filmstrip_size_px` large.

    Args:
        robot: The robot.
        qpos_frames: (n, nq) MuJoCo ``qpos`` per sample.
        times_s: (n,) sample times [s], non-decreasing.
        key_times_s: Label -> time [s], e.g. from
            :func:`armswing.experiment.key_frames.key_times_from_log`.
        path: The PNG to write (parent folders are created).
        camera: Camera settings (default :class:`SagittalCamera`); its look-at x is
            the middle of the key frames' CoM x range.

    Returns:
        ``path``.

    Raises:
        SimulationError: Bad input, a key time outside the motion, or no OpenGL backend.
    """
    camera = camera or SagittalCamera()
    qpos_frames = np.asarray(qpos_frames, dtype=float)
    times_s = np.asarray(times_s, dtype=float)
    if times_s.ndim != 1 or times_s.size == 0:
        raise SimulationError(f"times_s has shape {times_s.shape}: expected (n,) with n >= 1")
    labels = _key_frame_order(key_times_s, times_s)
    panels = _render_panels(robot, qpos_frames, times_s, [t for _, t in labels], camera)
    path = Path(path)
    _save_figure(panels, labels, path)
    return path
