"""Headless rendering of a jump: an H.264 video and a filmstrip of its key frames (Fig. 3).

The key frames' instants come from the jump's log (:mod:`armswing.experiment.key_frames`).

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
from armswing.render.video import render_video  # noqa: E402

__all__ = [
    "SagittalCamera",
    "filmstrip_size_px",
    "gl_backend",
    "render_filmstrip",
    "render_video",
]
