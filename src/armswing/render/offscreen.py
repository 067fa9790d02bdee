"""An offscreen renderer of MuJoCo qpos frames, on the context of :mod:`armswing.render.gl`.

It does what :class:`mujoco.Renderer` does (scene, ``MjrContext``, offscreen buffer,
``mjr_render`` then ``mjr_readPixels``) on a context armswing creates itself, because
:class:`mujoco.Renderer` takes its context class from ``MUJOCO_GL`` as it was when
``mujoco`` was first imported (see :mod:`armswing.render.gl`).
"""

from __future__ import annotations

from types import TracebackType
from typing import Any

import mujoco
import numpy as np

from armswing.errors import SimulationError
from armswing.render.gl import create_gl_context, no_backend_error
from armswing.robot.mujoco_model import build_mujoco_spec
from armswing.robot.robot import Robot

#: Visual groups drawn: the robot's boxes (1) and the world (0); not the contact spheres (2).
VISIBLE_GEOM_GROUPS = (0, 1)
MAX_SCENE_GEOMS = 2000


SKY_TOP_RGB = (0.97, 0.97, 0.98)
SKY_HORIZON_RGB = (0.80, 0.84, 0.90)


def rendering_model(robot: Robot) -> mujoco.MjModel:
    """The MuJoCo model of ``robot`` for rendering: the simulated one plus a light sky.

    It is :func:`armswing.robot.mujoco_model.build_mujoco_spec` (what
    ``build_mujoco_model`` compiles, so ``qpos`` means the same) with a gradient skybox
    texture, so that images have a paper-like light background instead of black.
    """
    spec = build_mujoco_spec(robot)
    spec.add_texture(
        name="armswing_render_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=256,
        height=1536,
        rgb1=list(SKY_TOP_RGB),
        rgb2=list(SKY_HORIZON_RGB),
    )
    return spec.compile()


def prepare_model_for_rendering(model: mujoco.MjModel, width: int, height: int) -> None:
    """Size the offscreen framebuffer of ``model`` for ``width`` x ``height`` and soften shadows.

    Args:
        model: Model to render (changed in place: only ``model.vis``).
        width: Image width [px].
        height: Image height [px].
    """
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    model.vis.quality.shadowsize = 2048
    model.vis.quality.offsamples = 4
    model.vis.headlight.ambient[:] = (0.35, 0.35, 0.35)
    model.vis.headlight.diffuse[:] = (0.45, 0.45, 0.45)


def _scene_option() -> mujoco.MjvOption:
    option = mujoco.MjvOption()
    option.geomgroup[:] = 0
    for group in VISIBLE_GEOM_GROUPS:
        option.geomgroup[group] = 1
    return option


class OffscreenRenderer:
    """Render RGB images of one model from a given camera, headless.

    Use as a context manager; the OpenGL context is freed on exit.

    Attributes:
        model: The model rendered (its ``vis`` prepared by :func:`prepare_model_for_rendering`).
        data: Scratch ``MjData`` the frames are rendered from.
        width, height: Image size [px].
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        if width < 2 or height < 2 or width % 2 or height % 2:
            raise SimulationError(
                f"image size {width}x{height} px: expected even width and height >= 2 "
                "(H.264 with yuv420p needs even sizes)"
            )
        prepare_model_for_rendering(model, width, height)
        self.model = model
        self.data = mujoco.MjData(model)
        self.width = width
        self.height = height
        self._gl_context: Any = create_gl_context(width, height)
        try:
            self._mjr_context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr_context)
        except Exception as e:
            self._gl_context.free()
            raise no_backend_error(e) from None
        self._scene = mujoco.MjvScene(model, maxgeom=MAX_SCENE_GEOMS)
        self._option = _scene_option()
        self._perturb = mujoco.MjvPerturb()
        self._viewport = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.zeros((height, width, 3), dtype=np.uint8)

    def render(self, camera: mujoco.MjvCamera) -> np.ndarray:
        """Render the current ``self.data`` (kinematics up to date) from ``camera``.

        Returns:
            (height, width, 3) uint8 RGB image, top row first.
        """
        self._gl_context.make_current()
        mujoco.mjv_updateScene(
            self.model,
            self.data,
            self._option,
            self._perturb,
            camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )
        mujoco.mjr_render(self._viewport, self._scene, self._mjr_context)
        mujoco.mjr_readPixels(self._rgb, None, self._viewport, self._mjr_context)
        return np.flipud(self._rgb).copy()

    def set_qpos(self, qpos: np.ndarray) -> None:
        """Set ``self.data.qpos`` and update what drawing needs: kinematics, CoM, lights."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def close(self) -> None:
        """Free the MuJoCo render context and the OpenGL context."""
        if self._gl_context is None:
            return
        self._gl_context.make_current()
        self._mjr_context.free()
        self._gl_context.free()
        self._gl_context = None

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
