"""Checks on a logged motion (MuJoCo qpos frames and their times) and its resampling."""

from __future__ import annotations

import mujoco
import numpy as np

from armswing.errors import SimulationError


def check_motion(qpos_frames: np.ndarray, times_s: np.ndarray, model: mujoco.MjModel) -> None:
    """Raise unless ``qpos_frames`` (n, nq) and ``times_s`` (n,) are one motion of ``model``.

    Args:
        qpos_frames: (n, model.nq) MuJoCo ``qpos`` per sample (quaternion w, x, y, z).
        times_s: (n,) sample times [s], non-decreasing.
        model: The MuJoCo model the frames belong to.

    Raises:
        SimulationError: Wrong shapes, non-finite values or decreasing times.
    """
    if qpos_frames.ndim != 2 or qpos_frames.shape[1] != model.nq:
        raise SimulationError(
            f"qpos_frames has shape {qpos_frames.shape}: expected (n, {model.nq}), "
            "one MuJoCo qpos per row"
        )
    if times_s.shape != (qpos_frames.shape[0],):
        raise SimulationError(
            f"times_s has shape {times_s.shape}: expected ({qpos_frames.shape[0]},), "
            "one time per qpos frame"
        )
    if qpos_frames.shape[0] == 0:
        raise SimulationError("qpos_frames is empty: expected at least one frame")
    if not (np.all(np.isfinite(qpos_frames)) and np.all(np.isfinite(times_s))):
        raise SimulationError("qpos_frames or times_s has NaN or infinite values: expected finite")
    if np.any(np.diff(times_s) < 0.0):
        raise SimulationError("times_s decreases: expected non-decreasing sample times")


def frame_times_s(times_s: np.ndarray, fps: int) -> np.ndarray:
    """The times [s] of video frames at ``fps`` spanning ``times_s``.

    ``t_k = t_0 + k / fps`` for ``k = 0 .. floor((t_end - t_0) fps)``.

    Args:
        times_s: (n,) sample times [s], non-decreasing.
        fps: Frames per second [1/s], > 0.

    Returns:
        (m,) frame times [s], m >= 1.
    """
    if fps <= 0:
        raise SimulationError(f"fps={fps}: expected a positive number of frames per second")
    duration_s = float(times_s[-1] - times_s[0])
    n_frames = int(np.floor(duration_s * fps + 1e-9)) + 1
    return np.asarray(times_s[0] + np.arange(n_frames) / fps, dtype=float)


def nearest_sample_indices(times_s: np.ndarray, query_times_s: np.ndarray) -> np.ndarray:
    """Index of the sample of ``times_s`` nearest to each query time (earlier one on ties).

    Args:
        times_s: (n,) sample times [s], non-decreasing.
        query_times_s: (m,) times [s].

    Returns:
        (m,) int indices into ``times_s``.
    """
    right = np.clip(np.searchsorted(times_s, query_times_s, side="left"), 0, len(times_s) - 1)
    left = np.clip(right - 1, 0, len(times_s) - 1)
    take_left = np.abs(query_times_s - times_s[left]) <= np.abs(times_s[right] - query_times_s)
    return np.where(take_left, left, right)
