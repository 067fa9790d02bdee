"""The per-phase settings live in the package's phases.toml, and the profiles use them."""

from __future__ import annotations

from armswing.wbc.config import WbcConfig
from armswing.wbc.profiles import ControllerProfile, phase_settings, whole_body_tracking


def test_the_phases_use_the_settings_file() -> None:
    table = phase_settings()
    ours, paper = ControllerProfile.named("armswing"), ControllerProfile.named("paper")
    for profile in (ours, paper):  # both profiles: the push-off horizon is a constraint
        jumping = profile.phase("jumping").config
        assert jumping.joint_limits.horizon_s == table["jumping"]["joint_limits"]["horizon_s"]
        assert jumping.posture.weight == table["jumping"]["posture"]["weight"]
    assert (
        ours.phase("flight").config.torso_level.weight == table["flight"]["torso_level"]["weight"]
    )
    assert "torso_level" not in paper.phase("flight").tasks
    tracking = ours.with_switches(flywheel_tracking_jumping=True).phase("jumping")
    assert tracking.config.pitch_momentum.kd == table["flywheel_tracking"]["pitch_momentum"]["kd"]
    assert ours.phase("jumping").config.pitch_momentum.kd == WbcConfig().pitch_momentum.kd
    whole_body = whole_body_tracking(ours.phase("jumping")).config.joint_trajectory.weight
    assert whole_body == table["whole_body_jumping"]["joint_trajectory"]["weight"]
    assert whole_body != WbcConfig().joint_trajectory.weight  # the file's, not the default
    assert set(table) == {"jumping", "flight", "flywheel_tracking", "rebound", "whole_body_jumping"}
