"""The OpenGL backend of armswing's offscreen rendering, headless by default.

MuJoCo renders through an OpenGL context that Python creates with one of three
backends, named by the environment variable ``MUJOCO_GL``:

- ``osmesa``: Mesa's off-screen software renderer (Debian ``libosmesa6``); needs no
  display and no GPU. armswing's default, because it depends on nothing but one
  shared library (no EGL device enumeration, no ``/dev/dri`` permissions).
- ``egl``: EGL without a window; the GPU's driver where there is one, else Mesa's
  software device (Debian ``libegl1``, ``libegl-mesa0``, ``libgl1-mesa-dri``).
- ``glfw``: a (hidden) window; needs a display.

``mujoco`` reads ``MUJOCO_GL`` once, when ``import mujoco`` runs, to pick the
context class that :class:`mujoco.Renderer` uses, and PyOpenGL reads
``PYOPENGL_PLATFORM`` once, when ``OpenGL`` is first imported (which ``import mujoco``
does not do). armswing therefore does not rely on import order: it picks the backend
from the environment itself (:func:`gl_backend`) and creates that backend's context
class directly (:func:`create_gl_context`), so rendering works headless even when
``mujoco`` was imported before the variable was set.
"""

from __future__ import annotations

import ctypes.util
import os
from typing import Any

from armswing.errors import SimulationError

DEFAULT_GL_BACKEND = "osmesa"
GL_BACKENDS = ("osmesa", "egl", "glfw")

#: What each backend needs installed: Debian packages (and the PyPI package PyOpenGL).
GL_BACKEND_PACKAGES = {
    "osmesa": "Debian package libosmesa6 and PyPI package PyOpenGL",
    "egl": "Debian packages libegl1, libegl-mesa0 and libgl1-mesa-dri and PyPI package PyOpenGL",
    "glfw": "a display (DISPLAY or WAYLAND_DISPLAY) and PyPI packages glfw and PyOpenGL",
}

_BACKEND_ALIASES = {
    "": None,
    "enable": "glfw",
    "enabled": "glfw",
    "on": "glfw",
    "true": "glfw",
    "1": "glfw",
}


def gl_backend(environ: dict[str, str] | None = None) -> str:
    """The OpenGL backend armswing renders with, from the environment.

    ``MUJOCO_GL`` when set to a known backend; else the backend PyOpenGL was told to
    use (``PYOPENGL_PLATFORM`` of ``osmesa`` or ``egl``), since a process can hold only
    one; else :data:`DEFAULT_GL_BACKEND`.

    Args:
        environ: The environment (default ``os.environ``).

    Returns:
        One of :data:`GL_BACKENDS`.

    Raises:
        SimulationError: ``MUJOCO_GL`` names no backend armswing can render with.
    """
    env = os.environ if environ is None else environ
    requested = env.get("MUJOCO_GL", "").lower().strip()
    if requested in GL_BACKENDS:
        return requested
    alias = _BACKEND_ALIASES.get(requested, "invalid")
    if alias is None:
        platform = env.get("PYOPENGL_PLATFORM", "").lower().strip()
        return platform if platform in ("osmesa", "egl") else DEFAULT_GL_BACKEND
    if alias == "invalid":
        raise SimulationError(
            f"MUJOCO_GL={requested!r} names no OpenGL backend armswing can render with: "
            f"expected one of {', '.join(GL_BACKENDS)} (or unset for {DEFAULT_GL_BACKEND})"
        )
    return alias


def set_default_gl_environment() -> str:
    """Set ``MUJOCO_GL`` and ``PYOPENGL_PLATFORM`` for :func:`gl_backend` where unset.

    Called when :mod:`armswing.render` is imported, so that code that later imports
    ``mujoco`` for the first time (and uses :class:`mujoco.Renderer` itself) renders
    headless too. Variables the user set are left as they are.

    Returns:
        The backend.
    """
    backend = gl_backend()
    if not os.environ.get("MUJOCO_GL", "").strip():
        os.environ["MUJOCO_GL"] = backend
    if backend in ("osmesa", "egl") and not os.environ.get("PYOPENGL_PLATFORM", "").strip():
        os.environ["PYOPENGL_PLATFORM"] = backend
    return backend


def _no_backend_error(backend: str, reason: BaseException | str) -> SimulationError:
    text = str(reason).strip().splitlines()[0] if str(reason).strip() else type(reason).__name__
    return SimulationError(
        f"no OpenGL context for offscreen rendering with MUJOCO_GL={backend} ({text}): "
        f"install {GL_BACKEND_PACKAGES[backend]} (.ci/install-system-deps.sh), "
        f"or set MUJOCO_GL to one of {', '.join(b for b in GL_BACKENDS if b != backend)}"
    )


_BACKEND_LIBRARY = {"osmesa": "OSMesa", "egl": "EGL"}


def _context_class(backend: str) -> Any:
    library = _BACKEND_LIBRARY.get(backend)
    if library is not None and ctypes.util.find_library(library) is None:
        raise _no_backend_error(backend, f"shared library lib{library} not found")
    platform = os.environ.get("PYOPENGL_PLATFORM", "").lower().strip()
    if backend in ("osmesa", "egl"):
        if platform and platform != backend:
            raise _no_backend_error(
                backend, f"PYOPENGL_PLATFORM={platform} selects another backend"
            )
        os.environ["PYOPENGL_PLATFORM"] = backend
    try:
        if backend == "osmesa":
            from mujoco.osmesa import GLContext
        elif backend == "egl":
            from mujoco.egl import GLContext
        else:
            from mujoco.glfw import GLContext
    except Exception as e:  # ImportError, or AttributeError from PyOpenGL without the library
        raise _no_backend_error(backend, e) from None
    return GLContext


def create_gl_context(width: int, height: int) -> Any:
    """A current OpenGL context of the backend :func:`gl_backend` for offscreen rendering.

    Args:
        width: Framebuffer width [px].
        height: Framebuffer height [px].

    Returns:
        The backend's ``GLContext`` (from ``mujoco.osmesa``, ``mujoco.egl`` or
        ``mujoco.glfw``), made current; call its ``free()`` when done.

    Raises:
        SimulationError: The backend cannot create a context (one line naming the
            backend and what to install).
    """
    backend = gl_backend()
    context_class = _context_class(backend)
    try:
        context = context_class(width, height)
        created = bool(getattr(context, "_context", True))  # glfw leaves None without display
        if created:
            context.make_current()
    except Exception as e:  # the backends raise RuntimeError, GLError, ctypes errors
        raise _no_backend_error(backend, e) from None
    if not created:
        raise _no_backend_error(backend, "the backend created no context")
    return context


def no_backend_error(reason: BaseException | str) -> SimulationError:
    """The one-line error for a failure of the current backend, e.g. in ``MjrContext``."""
    return _no_backend_error(gl_backend(), reason)
