"""Postures between postures and the arms at a swing angle (eq. 3), compiled: numpy's
elementwise values bit for bit, the fraction clipped to [0, 1] (NaN kept)."""

from __future__ import annotations

import numpy as np

from armswing.experiment.references import arm_reference_rad, posture_blend_rad
from armswing.robot.robot import Robot


def test_posture_blend_is_numpys(purple: Robot) -> None:
    rng = np.random.default_rng(5)
    for fraction in [*rng.uniform(-0.5, 1.5, 50), 0.0, 1.0]:
        start, end = rng.normal(size=purple.nu), rng.normal(size=purple.nu)
        f = min(max(float(fraction), 0.0), 1.0)
        out = posture_blend_rad(start, end, fraction)
        np.testing.assert_array_equal(out, start + f * (end - start))
        assert out is not start and out is not end
    assert np.isnan(posture_blend_rad(start, end, float("nan"))).all()
    np.testing.assert_array_equal(posture_blend_rad(start, end, 7.0), start + 1.0 * (end - start))


def test_arm_reference_turns_the_swing_joints(purple: Robot) -> None:
    rng = np.random.default_rng(6)
    mask = purple.swing_mask
    assert mask.any() and not mask.all()
    for sign in (1.0, -1.0):
        posture = rng.normal(size=purple.nu)
        theta = float(rng.normal())
        once = arm_reference_rad(posture, mask, theta, sign)
        expected = posture.copy()
        expected[mask] += sign * theta
        np.testing.assert_array_equal(once, expected)
        twice = arm_reference_rad(once, mask, theta, sign)  # a series' rebound turns again
        expected[mask] += sign * theta
        np.testing.assert_array_equal(twice, expected)
        np.testing.assert_array_equal(once[~mask], posture[~mask])
        assert once is not posture
