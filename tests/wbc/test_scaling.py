"""The WBC's scaling law: Purple unchanged, other robots scaled by w0 = sqrt(g / l) and m g.

In pendulum time (t * w0) and body-weight units the scaled controller of any robot is
Purple's: its gains over w0^2 (kp) and w0 (kd) are Purple's, and every cost term weighs
the same dimensionless residual alike.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.wbc.config import WbcConfig
from armswing.wbc.scaling import REFERENCE_LEG_LENGTH_M, REFERENCE_MASS_KG, RobotScale, scale_wbc


def test_purple_keeps_its_defaults_exactly() -> None:
    purple = RobotScale(REFERENCE_MASS_KG, REFERENCE_LEG_LENGTH_M)
    assert scale_wbc(WbcConfig(), purple) == WbcConfig()


def test_a_smaller_lighter_robot_in_closed_form() -> None:
    base = WbcConfig()
    small = RobotScale(REFERENCE_MASS_KG / 3.0, REFERENCE_LEG_LENGTH_M / 2.0)
    s = scale_wbc(base, small)
    r2 = 2.0  # (w0 / w0_ref)^2 = l_ref / l
    for task in ("com", "foot", "foot_level", "torso_level", "posture"):
        a, b = getattr(base, task), getattr(s, task)
        assert b.kp == pytest.approx(a.kp * r2) and b.kd == pytest.approx(a.kd * math.sqrt(r2))
        assert b.weight == pytest.approx(a.weight / r2**2)
    moment = (1.0 / 3.0) * 0.5  # m l / (m_ref l_ref)
    assert s.pitch_momentum.weight == pytest.approx(base.pitch_momentum.weight / moment**2)
    assert s.torque_regularisation == pytest.approx(base.torque_regularisation / moment**2)
    assert s.force_regularisation == pytest.approx(base.force_regularisation * 9.0)
    assert s.acceleration_regularisation == pytest.approx(base.acceleration_regularisation / 4.0)
    assert s.contact.max_normal_force_n == pytest.approx(base.contact.max_normal_force_n / 3.0)
    assert s.joint_limits.horizon_s == pytest.approx(base.joint_limits.horizon_s / math.sqrt(r2))
    assert s.arm_hold.kp_1_s2 == pytest.approx(base.arm_hold.kp_1_s2 * r2)
    # In pendulum units the CoM task is Purple's: kp / w0^2 and kd / w0 unchanged.
    w0_ref, w0 = math.sqrt(9.81 / REFERENCE_LEG_LENGTH_M), math.sqrt(9.81 / small.leg_length_m)
    assert s.com.kp / w0**2 == pytest.approx(base.com.kp / w0_ref**2)
    assert s.com.kd / w0 == pytest.approx(base.com.kd / w0_ref)


def test_a_run_scales_its_controllers_to_its_robot() -> None:
    purple = JumpRun(JumpConfig())
    assert purple.robot_scale.frequency_ratio == 1.0 and purple.robot_scale.mass_ratio == 1.0
    assert (
        purple.controllers["landing"].phase_wbc.config == JumpConfig().phase_wbc("landing").config
    )
    mini = JumpRun(JumpConfig(robot="minibiped", height_m=0.08, distance_m=0.05))
    ratio = mini.robot_scale.frequency_ratio
    assert ratio > 1.2  # a shorter leg: a faster pendulum
    got = mini.controllers["landing"].phase_wbc.config
    want = JumpConfig().phase_wbc("landing").config
    assert got.com.kp == pytest.approx(want.com.kp * ratio**2)
    assert asdict(got) != asdict(want)
