"""The filmstrip PNG: expected size, not blank, one panel per key time, motion visible."""

from __future__ import annotations

from pathlib import Path
from typing import Any as Motion  # the conftest fixture `motion` (a Motion)

import numpy as np
import pytest
from PIL import Image

from armswing.errors import SimulationError
from armswing.render import filmstrip_size_px, render_filmstrip
from armswing.render.filmstrip import LABEL_BAND_PX, PANEL_WIDTH_PX
from armswing.robot.robot import Robot

KEY_TIMES_S = {"crouch": 0.5, "take-off": 0.3, "apex": 0.55, "touch-down": 0.8, "rest": 1.0}


def test_filmstrip_png_size_and_content(purple: Robot, motion: Motion, tmp_path: Path) -> None:
    path = render_filmstrip(
        purple, motion.qpos_frames, motion.times_s, KEY_TIMES_S, tmp_path / "fig" / "filmstrip.png"
    )
    assert [p.name for p in path.parent.iterdir()] == ["filmstrip.png"]
    image = np.asarray(Image.open(path).convert("RGB")).astype(float)
    assert filmstrip_size_px(5) == (1600, 536)
    assert (image.shape[1], image.shape[0]) == filmstrip_size_px(5)
    panels = [
        image[LABEL_BAND_PX:, k * PANEL_WIDTH_PX : (k + 1) * PANEL_WIDTH_PX] for k in range(5)
    ]
    assert min(float(p.std()) for p in panels) > 20.0
    # take-off (t=0.3) and crouch (t=0.5) differ in posture and height
    assert np.abs(panels[0] - panels[1]).mean() > 1.0
    # the label band holds dark text on white
    band = image[:LABEL_BAND_PX]
    assert band.max() == 255.0 and band.min() < 100.0


def test_key_time_outside_motion_is_refused(purple: Robot, motion: Motion, tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match=r"key time 'rest' = 3.0 s is outside the motion"):
        render_filmstrip(
            purple, motion.qpos_frames, motion.times_s, {"rest": 3.0}, tmp_path / "f.png"
        )
    with pytest.raises(SimulationError, match="key_times_s is empty"):
        render_filmstrip(purple, motion.qpos_frames, motion.times_s, {}, tmp_path / "f.png")
    assert list(tmp_path.iterdir()) == []
