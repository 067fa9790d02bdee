"""The mp4 of a synthetic motion: written headless, decodable, right size and count, not blank."""

from __future__ import annotations

from pathlib import Path
from typing import Any as Motion  # the conftest fixture `motion` (a Motion)

import imageio_ffmpeg
import numpy as np
import pytest

from armswing.errors import SimulationError
from armswing.render import render_video
from armswing.render.frames import frame_times_s, nearest_sample_indices
from armswing.render.video import atomic_output_path
from armswing.robot.robot import Robot

MIN_PIXEL_STD = 20.0  # a blank (one-colour) frame has 0; a rendered scene ~40
MIN_MEAN_ABS_DIFF = 1.0  # mean |difference| [0..255] between frames of a moving robot


def decode(path: Path) -> tuple[dict, list[np.ndarray]]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    frames = [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]
    return meta, frames


@pytest.fixture(scope="module")
def video(purple: Robot, motion: Motion, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("video") / "sub" / "jump.mp4"
    return render_video(purple, motion.qpos_frames, motion.times_s, out, fps=30)


def test_video_is_h264_with_expected_frames_and_size(video: Path) -> None:
    assert video.is_file()
    assert [p.name for p in video.parent.iterdir()] == ["jump.mp4"]  # no temporary left
    meta, frames = decode(video)
    assert meta["codec"] == "h264"
    assert meta["size"] == (640, 480)
    assert len(frames) == 31  # 1.0 s at 30 fps, both ends included
    assert all(f.shape == (480, 640, 3) for f in frames)


def test_video_frames_are_not_blank_and_show_motion(video: Path) -> None:
    _, frames = decode(video)
    assert min(float(f.std()) for f in frames) > MIN_PIXEL_STD
    first, middle = frames[0].astype(float), frames[len(frames) // 2].astype(float)
    assert np.abs(first - middle).mean() > MIN_MEAN_ABS_DIFF


def test_static_motion_gives_identical_frames_apart_from_coding(
    purple: Robot, motion: Motion, tmp_path: Path
) -> None:
    still = np.repeat(motion.qpos_frames[:1], 5, axis=0)
    path = render_video(
        purple, still, np.linspace(0.0, 0.2, 5), tmp_path / "still.mp4", width=160, height=120
    )
    _, frames = decode(path)
    assert len(frames) == 7
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() < MIN_MEAN_ABS_DIFF


def test_bad_qpos_shape_raises_and_writes_nothing(
    purple: Robot, motion: Motion, tmp_path: Path
) -> None:
    path = tmp_path / "bad.mp4"
    with pytest.raises(SimulationError, match=r"qpos_frames has shape \(101, 5\): expected"):
        render_video(purple, motion.qpos_frames[:, :5], motion.times_s, path)
    assert list(tmp_path.iterdir()) == []


def test_odd_image_size_is_refused(purple: Robot, motion: Motion, tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match="image size 321x240 px: expected even"):
        render_video(
            purple, motion.qpos_frames, motion.times_s, tmp_path / "o.mp4", width=321, height=240
        )
    assert list(tmp_path.iterdir()) == []


def test_atomic_output_path_leaves_target_untouched_on_error(tmp_path: Path) -> None:
    target = tmp_path / "out.mp4"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_output_path(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("encoder died")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.mp4"]


def test_frame_times_span_the_motion() -> None:
    times_s = np.array([0.0, 0.01, 0.02, 0.5, 1.0])
    np.testing.assert_allclose(frame_times_s(times_s, 4), [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_array_equal(frame_times_s(np.array([2.0]), 30), [2.0])
    with pytest.raises(SimulationError, match="fps=0: expected a positive"):
        frame_times_s(times_s, 0)


def test_nearest_sample_indices() -> None:
    times_s = np.array([0.0, 0.1, 0.2, 0.3])
    query = np.array([-1.0, 0.0, 0.04, 0.05, 0.06, 0.29, 5.0])
    np.testing.assert_array_equal(nearest_sample_indices(times_s, query), [0, 0, 0, 0, 1, 3, 3])
