"""An H.264 video (mp4) of a motion, seen from the side, rendered offscreen.

Frames are encoded by the ffmpeg binary that the PyPI package ``imageio-ffmpeg`` ships
(libx264, yuv420p, so that any player opens the file), piped raw RGB from memory. The
video is written to a temporary file beside the target and renamed onto it only when
complete, so a failed render leaves no half-written video behind.
"""

from __future__ import annotations

import os
from collections.abc import Generator, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from armswing.errors import SimulationError
from armswing.render.camera import SagittalCamera, free_camera
from armswing.render.frames import check_motion, frame_times_s, nearest_sample_indices
from armswing.render.offscreen import OffscreenRenderer, rendering_model
from armswing.robot.robot import Robot

H264_CRF = 20  # constant rate factor of libx264: 0 lossless .. 51 worst; ~18-23 looks clean


@contextmanager
def atomic_output_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` that is renamed onto ``path`` if the block succeeds.

    The temporary name keeps the suffix of ``path`` (tools infer the format from it). On
    an exception the temporary file is removed and ``path`` is left as it was.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _ffmpeg_writer(path: Path, width: int, height: int, fps: int) -> Generator[None, Any, None]:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise SimulationError(
            "cannot write mp4: the PyPI package imageio-ffmpeg is not installed"
        ) from None
    writer = imageio_ffmpeg.write_frames(
        str(path),
        (width, height),
        fps=fps,
        codec="libx264",
        pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p",
        quality=None,
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-crf", str(H264_CRF), "-movflags", "+faststart"],
    )
    writer.send(None)  # start ffmpeg
    return writer


def render_video(
    robot: Robot,
    qpos_frames: np.ndarray,
    times_s: np.ndarray,
    path: Path,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    camera: SagittalCamera | None = None,
) -> Path:
    """Render a motion of ``robot`` to an H.264 mp4 seen from the side.

    The samples are resampled to ``fps`` by taking, for each frame time
    ``t_k = t_0 + k / fps``, the sample nearest in time; the camera's look-at point
    follows the CoM's x at each frame (height fixed, see :mod:`armswing.render.camera`).

    Args:
        robot: The robot; its MuJoCo model is
            :func:`armswing.render.offscreen.rendering_model`.
        qpos_frames: (n, nq) MuJoCo ``qpos`` per sample.
        times_s: (n,) sample times [s], non-decreasing.
        path: The mp4 to write (parent folders are created).
        fps: Video frame rate [1/s].
        width: Image width [px], even.
        height: Image height [px], even.
        camera: Camera settings (default :class:`SagittalCamera`).

    Returns:
        ``path``.

    Raises:
        SimulationError: Bad input, no OpenGL backend, or ffmpeg failed.
    """
    camera = camera or SagittalCamera()
    qpos_frames = np.asarray(qpos_frames, dtype=float)
    times_s = np.asarray(times_s, dtype=float)
    model = rendering_model(robot)
    check_motion(qpos_frames, times_s, model)
    indices = nearest_sample_indices(times_s, frame_times_s(times_s, fps))
    path = Path(path)
    with OffscreenRenderer(model, width, height) as renderer, atomic_output_path(path) as tmp:
        writer = _ffmpeg_writer(tmp, width, height, fps)
        try:
            for i in indices:
                renderer.set_qpos(qpos_frames[i])
                com_x_m = float(renderer.data.subtree_com[0][0])
                writer.send(renderer.render(free_camera(camera, com_x_m)))
        except (OSError, RuntimeError) as e:  # ffmpeg died: broken pipe or its error
            raise SimulationError(f"ffmpeg failed writing '{path}': {e}") from None
        finally:
            writer.close()
    return path
