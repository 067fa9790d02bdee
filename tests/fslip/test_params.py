"""F-SLIP parameters from the robot and planner settings: values and refusals."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from armswing.errors import ConfigError
from armswing.fslip import FslipParams, PlannerSettings
from armswing.fslip.params import fslip_quantities, swing_joint_sign
from armswing.robot.robot import Robot


def test_params_come_from_the_robot(purple: Robot, params: FslipParams) -> None:
    fq = fslip_quantities(purple)
    assert params.mass_kg == pytest.approx(purple.mass_kg)
    assert params.flywheel_inertia_kg_m2 == pytest.approx(fq.flywheel_inertia_kg_m2)
    # Eq. (9) with eq. (3): tau <= I * theta_dd_max, theta_dd_max what the shoulders give.
    assert params.flywheel_torque_limit_nm == pytest.approx(
        fq.flywheel_inertia_kg_m2 * fq.flywheel_acceleration_limit_rad_s2
    )
    assert params.flywheel_rate_limit_rad_s == pytest.approx(
        purple.limits.speed_rad_s[purple.swing_mask].min()
    )
    assert params.leg_length_crouch_m < params.com_height_standing_m < params.leg_length_extended_m
    assert params.friction == purple.config.friction


def test_flywheel_angle_range_is_the_swing_joints_range(purple: Robot, params: FslipParams) -> None:
    """theta about +y maps to the swing joints by a sign; both ends are joint limits."""
    sign = swing_joint_sign(purple)
    idx = np.flatnonzero(purple.swing_mask)
    standing = purple.posture("standing")[7:]
    for theta in (params.flywheel_angle_lower_rad, params.flywheel_angle_upper_rad):
        q = standing[idx] + sign * theta
        assert np.all(q >= purple.position_lower_rad[idx] - 1e-12)
        assert np.all(q <= purple.position_upper_rad[idx] + 1e-12)
    assert (
        params.flywheel_angle_lower_rad
        < params.flywheel_angle_crouch_rad
        < (params.flywheel_angle_upper_rad)
    )


def test_swing_sign_matches_the_centroidal_momentum(purple: Robot) -> None:
    """Turning the swing joints by +sign rad/s gives positive pitch momentum about +y."""
    q = purple.posture("standing")
    v = np.zeros(purple.nv)
    v[6 + np.flatnonzero(purple.swing_mask)] = swing_joint_sign(purple)
    data = purple.model.createData()
    h = pin.computeCentroidalMomentum(purple.model, data, q, v)
    assert h.angular[1] > 0.0


def test_leg_force_limit_saturates_one_leg_joint_at_crouch(
    purple: Robot, params: FslipParams
) -> None:
    q = purple.posture("crouch")
    model, data = purple.model, purple.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    ratios = []
    for fid in purple.foot_frame_ids:
        jz = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[2, 6:]
        tau = np.abs(jz) * params.leg_force_limit_n / 2.0
        ratios.append(np.max(tau / purple.limits.torque_nm))
    assert max(ratios) == pytest.approx(1.0)
    assert params.leg_force_limit_n > 2.0 * params.weight_n


def test_bad_params_are_refused(params: FslipParams) -> None:
    with pytest.raises(ConfigError, match=r"FslipParams.mass_kg = -1.0 must be > 0"):
        dataclasses.replace(params, mass_kg=-1.0)
    with pytest.raises(ConfigError, match=r"FslipParams.friction = nan must be a finite number"):
        dataclasses.replace(params, friction=math.nan)
    with pytest.raises(ConfigError, match=r"must be shorter than leg_length_extended_m"):
        dataclasses.replace(params, leg_length_crouch_m=0.9)
    with pytest.raises(ConfigError, match=r"cannot carry the weight"):
        dataclasses.replace(params, leg_force_limit_n=100.0)


def test_bad_settings_are_refused() -> None:
    with pytest.raises(
        ConfigError, match=r"PlannerSettings.jump_knots = 2 must be an integer >= 3"
    ):
        PlannerSettings(jump_knots=2)
    with pytest.raises(
        ConfigError, match=r"PlannerSettings.c1 = -1.0 must be a finite number >= 0"
    ):
        PlannerSettings(c1=-1.0)
    with pytest.raises(ConfigError, match=r"PlannerSettings.jump_duration_s = inf must be"):
        PlannerSettings(jump_duration_s=math.inf)
    with pytest.raises(ConfigError, match=r"leg_angle_limit_rad = 2.0 must be < pi/2"):
        PlannerSettings(leg_angle_limit_rad=2.0)
