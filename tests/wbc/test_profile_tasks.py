"""Controller profiles and WBC overrides as data: task lists, weights, switches, errors.

No simulation: each profile's phase is compared with the paper's task lists (sec. IV) and
with the weights this project documents (docs/paper-notes.md, "Controller profiles").
"""

from __future__ import annotations

import math

import pytest

from armswing.errors import ConfigError
from armswing.wbc import WbcConfig
from armswing.wbc.config import TaskGains
from armswing.wbc.overrides import apply_table, base_config, phase_with_overrides, split_phases
from armswing.wbc.profiles import (
    CONTROLLER_PHASES,
    EXTRA_TASKS,
    ControllerProfile,
    PhaseWbc,
    regularisation_ratio,
)

PAPER = {
    "jumping": ("com", "pitch_momentum"),
    "flight": ("feet", "foot_level"),
    "landing": ("com", "torso_level"),
}


def test_the_paper_profile_is_the_papers_task_lists_with_default_weights() -> None:
    profile = ControllerProfile.named("paper")
    assert profile.name == "paper" and profile.switches() == dict.fromkeys(EXTRA_TASKS, False)
    base = WbcConfig()
    for phase, tasks in PAPER.items():
        p = profile.phase(phase)
        assert p.phase == phase and p.tasks == tasks and not p.track_planned_flywheel
        cfg = p.config
        # every task at the documented default weight; only the push-off look-ahead differs
        assert cfg.com == base.com and cfg.torso_level == base.torso_level
        assert cfg.foot == base.foot and cfg.foot_level == base.foot_level
        assert cfg.pitch_momentum == base.pitch_momentum
        expected_horizon = 0.01 if phase == "jumping" else base.joint_limits.horizon_s
        assert cfg.joint_limits.horizon_s == expected_horizon
    stand = profile.phase("stand")
    assert stand.phase == "stand" and stand.tasks == ("com", "torso_level", "posture")


def test_the_armswing_profile_switches_each_extra_task() -> None:
    profile = ControllerProfile.named("armswing")
    assert profile == ControllerProfile() and profile.name == "armswing"
    assert profile.switches() == {
        "push_off_posture": True,
        "push_off_torso_bound": True,
        "flight_torso_level": True,
        "flight_posture": True,
        "landing_posture": True,
        "landing_pitch_momentum": False,
        "flywheel_tracking_jumping": False,
        "flywheel_tracking_landing": False,
    }
    assert list(profile.switches()) == list(EXTRA_TASKS)
    jumping = profile.phase("jumping")
    assert jumping.tasks == ("com", "pitch_momentum", "posture", "torso_bound")
    assert jumping.config.posture.weight == 1e-3
    assert jumping.config.posture.kp == WbcConfig().posture.kp
    flight = profile.phase("flight")
    assert flight.tasks == ("feet", "foot_level", "torso_level", "posture")
    assert flight.config.torso_level == TaskGains(weight=10.0, kp=200.0, kd=30.0)
    landing = profile.phase("landing")
    assert landing.tasks == ("com", "torso_level", "posture")
    assert landing.config.posture == WbcConfig().posture


def test_each_switch_alone_changes_only_its_phase() -> None:
    paper = ControllerProfile.named("paper")
    for name in EXTRA_TASKS:
        on = paper.with_switches(**{name: True})
        changed = [ph for ph in CONTROLLER_PHASES if on.phase(ph) != paper.phase(ph)]
        expected = {
            "push_off_posture": ["jumping"],
            "push_off_torso_bound": ["jumping"],
            "flight_torso_level": ["flight"],
            "flight_posture": ["flight"],
            "landing_posture": ["landing"],
            "landing_pitch_momentum": ["landing"],
            "flywheel_tracking_jumping": ["jumping"],
            "flywheel_tracking_landing": ["landing"],
        }[name]
        assert changed == expected, name
    tracking = paper.with_switches(flywheel_tracking_landing=True).phase("landing")
    assert tracking.tasks == ("com", "torso_level", "pitch_momentum")
    assert tracking.track_planned_flywheel and tracking.config.pitch_momentum.kd == 20.0
    momentum = paper.with_switches(landing_pitch_momentum=True).phase("landing")
    assert momentum.tasks[-1] == "pitch_momentum" and not momentum.track_planned_flywheel
    assert momentum.config.pitch_momentum.kd == 0.0
    jumping = paper.with_switches(flywheel_tracking_jumping=True).phase("jumping")
    assert jumping.track_planned_flywheel and jumping.config.pitch_momentum.kd == 20.0


def test_profile_errors_name_what_is_wrong() -> None:
    with pytest.raises(
        ConfigError,
        match=r"^unknown controller profile 'mine': expected one of \('paper', 'armswing'\)$",
    ):
        ControllerProfile.named("mine")
    with pytest.raises(ConfigError, match=r"^unknown controller switch\(es\) \['arms'\]; known"):
        ControllerProfile().with_switches(arms=True)
    with pytest.raises(ConfigError, match=r"^unknown controller phase 'crouch': expected one of"):
        ControllerProfile().phase("crouch")
    with pytest.raises(ConfigError, match=r"^phase 'landing': unknown task\(s\) \['torso'\]"):
        PhaseWbc("landing", ("com", "torso"), WbcConfig())
    with pytest.raises(ConfigError, match=r"^phase 'landing': tracking the planned flywheel"):
        PhaseWbc("landing", ("com",), WbcConfig(), track_planned_flywheel=True)
    assert ControllerProfile().to_dict() == {"name": "armswing", **ControllerProfile().switches()}


def test_regularisation_ratio_is_the_largest_regularisation_over_the_lightest_task() -> None:
    cfg = WbcConfig(
        acceleration_regularisation=1e-6, force_regularisation=3e-5, torque_regularisation=2e-5
    )
    assert regularisation_ratio(
        PhaseWbc("jumping", ("com", "pitch_momentum"), cfg)
    ) == pytest.approx(3e-5 / 10.0)
    assert regularisation_ratio(PhaseWbc("flight", ("feet", "foot_level"), cfg)) == pytest.approx(
        3e-5 / 50.0
    )
    light = WbcConfig(posture=TaskGains(weight=1e-4), acceleration_regularisation=5e-5)
    assert regularisation_ratio(PhaseWbc("stand", ("com", "posture"), light)) == pytest.approx(0.5)
    heavy = WbcConfig(torque_regularisation=1.0, torso_level=TaskGains(weight=4.0))
    assert regularisation_ratio(PhaseWbc("landing", ("torso_level",), heavy)) == 0.25


def test_wbc_overrides_apply_by_name_per_phase() -> None:
    table = {
        "com": {"kp": 200.0, "weight": 50},
        "torque_regularisation": 1e-4,
        "contact": {"friction_scale": 0.5},
        "landing": {"torso_level": {"weight": 5.0}},
    }
    common, phases = split_phases(table)
    assert set(common) == {"com", "torque_regularisation", "contact"}
    assert phases == {"landing": {"torso_level": {"weight": 5.0}}}
    base = base_config(table)
    assert base.com == TaskGains(weight=50.0, kp=200.0, kd=25.0)
    assert isinstance(base.com.weight, float)
    assert base.torque_regularisation == 1e-4 and base.contact.friction_scale == 0.5
    landing = phase_with_overrides(ControllerProfile().phase("landing", base), table)
    assert landing.config.torso_level.weight == 5.0 and landing.config.com.kp == 200.0
    flight = ControllerProfile().phase("flight", base)
    assert phase_with_overrides(flight, table) is flight


def test_wbc_override_errors_name_the_key() -> None:
    cases = {
        "'wbc.com' must be a table, got 3": {"com": 3},
        "'wbc.com.kp' must be a number, got 'a'": {"com": {"kp": "a"}},
        "'wbc.com.kp' must be a number, got True": {"com": {"kp": True}},
        "'wbc.force_regularisation' must be finite, got inf": {"force_regularisation": math.inf},
        "unknown key 'wbc.com.kq'; known keys are ['kd', 'kp', 'weight']": {"com": {"kq": 1}},
        "'wbc.com': task gains must be non-negative": {"com": {"kp": -1.0}},
    }
    for message, table in cases.items():
        with pytest.raises(ConfigError) as error:
            apply_table(WbcConfig(), table, "wbc")
        assert str(error.value).startswith(message), (message, str(error.value))
    with pytest.raises(
        ConfigError, match=r"^'wbc.flight' must be a table of that phase's settings$"
    ):
        split_phases({"flight": 1.0})
