"""Headless rendering of a jump: an H.264 video and a filmstrip of its key frames (Fig. 3).

Importing this package sets ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) to armswing's
headless default where the user did not set them; rendering itself does not depend on
that order (see :mod:`armswing.render.gl`).
"""

from __future__ import annotations

from armswing.render.gl import set_default_gl_environment

set_default_gl_environment()

from armswing.render.camera import SagittalCamera  # noqa: E402
from armswing.render.filmstrip import filmstrip_size_px, render_filmstrip  # noqa: E402
from armswing.render.gl import gl_backend  # noqa: E402
from armswing.render.key_frames import KEY_FRAMES, PHASES, key_times_from_log  # noqa: E402
from armswing.render.video import render_video  # noqa: E402

__all__ = [
    "KEY_FRAMES",
    "PHASES",
    "SagittalCamera",
    "filmstrip_size_px",
    "gl_backend",
    "key_times_from_log",
    "render_filmstrip",
    "render_video",
]
