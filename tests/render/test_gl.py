"""Choice of the OpenGL backend and the error when none works."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from armswing.errors import SimulationError
from armswing.render.gl import DEFAULT_GL_BACKEND, gl_backend


def test_backend_from_environment() -> None:
    assert DEFAULT_GL_BACKEND == "osmesa"
    assert gl_backend({}) == "osmesa"
    assert gl_backend({"MUJOCO_GL": " EGL "}) == "egl"
    assert gl_backend({"MUJOCO_GL": "osmesa"}) == "osmesa"
    assert gl_backend({"MUJOCO_GL": "1"}) == "glfw"
    assert gl_backend({"PYOPENGL_PLATFORM": "egl"}) == "egl"


def test_unknown_backend_is_refused() -> None:
    with pytest.raises(SimulationError, match="MUJOCO_GL='vulkan' names no OpenGL backend"):
        gl_backend({"MUJOCO_GL": "vulkan"})


def test_import_sets_headless_default_when_unset() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    code = "import os, armswing.render; print(os.environ['MUJOCO_GL'], os.environ['PYOPENGL_PLATFORM'])"
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    assert out.stdout.split() == ["osmesa", "osmesa"]


def test_missing_backend_gives_one_line_error_naming_it() -> None:
    """glfw without a display cannot make a context: the error names glfw and what to do."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("DISPLAY", "WAYLAND_DISPLAY", "PYOPENGL_PLATFORM")
    }
    env["MUJOCO_GL"] = "glfw"
    code = (
        "from armswing.render.gl import create_gl_context\n"
        "from armswing.errors import SimulationError\n"
        "try:\n    create_gl_context(64, 64)\n"
        "except SimulationError as e:\n    print(e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    message = out.stdout.strip()
    assert "\n" not in message
    assert message.startswith("no OpenGL context for offscreen rendering with MUJOCO_GL=glfw")
    assert "a display (DISPLAY or WAYLAND_DISPLAY)" in message
