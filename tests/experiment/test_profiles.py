"""The controller profiles in the nominal jumps (paper and armswing, AS and NAS).

Each of the four nominal runs (h = 0.15 m, d = 0.1 m) is simulated once per test session;
the checks read their logs: the tasks of each phase's QP, the NAS arm hold in every QP
solution, the fallback ticks, and a fall reported as a fall.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.cli import main
from armswing.experiment.config import load_jump_config
from armswing.experiment.run import JumpOutcome
from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot
from armswing.wbc import ControllerProfile, JointHoldConfig, PhaseController
from armswing.wbc.profiles import EXTRA_TASKS, regularisation_ratio
from default_jumps import DEFAULT_JUMPS_GROUP, default_jump

PAPER_TASKS_PER_PHASE = {
    # sec. IV: costs (22)-(23), (30)-(31) for both feet, (35)-(36)
    "jumping": ["com", "pitch_momentum"],
    "flight": ["feet", "feet", "foot_level", "foot_level"],
    "landing": ["com", "torso_level"],
}


pytestmark = pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)


@pytest.fixture(scope="session")
def nominal() -> dict[tuple[str, str], JumpOutcome]:
    return {
        (profile, scenario): default_jump(profile, scenario)
        for profile in ("paper", "armswing")
        for scenario in ("AS", "NAS")
    }


def test_the_paper_profile_holds_only_the_papers_tasks(
    nominal: dict[tuple[str, str], JumpOutcome], purple: Robot
) -> None:
    for scenario in ("AS", "NAS"):
        tasks = nominal["paper", scenario].metadata["controller"]["tasks"]
        for phase, expected in PAPER_TASKS_PER_PHASE.items():
            assert tasks[phase] == expected, (scenario, phase)
    # and so do the controllers themselves, their regularisation 100x below every task
    profile = ControllerProfile.named("paper")
    for phase, expected in PAPER_TASKS_PER_PHASE.items():
        controller = PhaseController(purple, profile.phase(phase), arm_swing=False)
        assert controller.task_names == expected
        assert controller.posture is None and controller.qp.joint_hold.active
        assert regularisation_ratio(profile.phase(phase)) <= 1e-2


def test_the_armswing_profile_adds_its_switched_extras(
    nominal: dict[tuple[str, str], JumpOutcome],
) -> None:
    tasks = nominal["armswing", "AS"].metadata["controller"]["tasks"]
    assert tasks["jumping"] == ["com", "pitch_momentum", "posture", "torso_bound"]
    assert tasks["flight"][-2:] == ["torso_level", "posture"]
    assert tasks["landing"] == ["com", "torso_level", "posture"]
    switches = nominal["armswing", "AS"].metadata["controller"]["switches"]
    assert set(switches) == set(EXTRA_TASKS)


def test_nas_arm_accelerations_are_the_hold_law_in_every_qp_solution(
    nominal: dict[tuple[str, str], JumpOutcome], purple: Robot
) -> None:
    hold = JointHoldConfig()  # the default gains, from the config class, not the controller
    q0 = purple.posture("standing")[7:]
    for profile in ("paper", "armswing"):
        log = nominal[profile, "NAS"].log
        solved = ~log.column("fallback")
        assert solved.sum() > 1000
        for i, joint in enumerate(purple.joint_names):
            if joint not in purple.config.arm_joints:
                continue
            q, qd = log.column(f"q_{joint}_rad"), log.column(f"qd_{joint}_rad_s")
            law = hold.kp_1_s2 * (q0[i] - q) - hold.kd_1_s * qd
            error = np.abs(log.column(f"qdd_cmd_{joint}_rad_s2") - law)[solved]
            assert error.max() <= 1e-9 * (1.0 + np.abs(law[solved]).max()), (profile, joint)
        # AS leaves them free: somewhere the arms do not follow that law
    log = nominal["armswing", "AS"].log
    joint = purple.config.swing_joints[0]
    i = purple.joint_names.index(joint)
    law = hold.kp_1_s2 * (q0[i] - log.column(f"q_{joint}_rad")) - hold.kd_1_s * log.column(
        f"qd_{joint}_rad_s"
    )
    assert np.abs(log.column(f"qdd_cmd_{joint}_rad_s2") - law).max() > 1.0


def test_no_fallback_tick_in_the_jumps_that_land(
    nominal: dict[tuple[str, str], JumpOutcome],
) -> None:
    for key, outcome in nominal.items():
        result = outcome.metadata["result"]
        if result["fell"]:
            continue  # a fall is a result (next test); its last ticks may not be solvable
        assert result["qp_fallbacks"] == 0, key
        assert not outcome.log.column("fallback").any(), key
        # the take-off time is the first tick of the stretch with both feet unloaded
        t = outcome.log.column("time_s")
        takeoff = result["phase_switch_times_s"]["flight"]
        i = int(np.searchsorted(t, takeoff))
        assert not outcome.log.column("contact_left")[i]
        assert not outcome.log.column("contact_right")[i]
        assert (
            outcome.log.column("contact_left")[i - 1] or outcome.log.column("contact_right")[i - 1]
        )
        assert outcome.log.column("phase")[i] == "flight"


def test_the_paper_profiles_runs_land(
    nominal: dict[tuple[str, str], JumpOutcome],
) -> None:
    """What the paper's controller gives on Purple (docs/paper-notes.md, "The paper's
    controller as written on Purple"): NAS lands and comes to rest (in every noise seed of
    ``armswing compare``); AS lands, but its arms keep swinging, and whether they settle
    below the rest threshold before the time-out differs from seed to seed."""
    nas = nominal["paper", "NAS"].metadata["result"]
    assert (nas["status"], nas["end"], nas["fell"]) == ("ok", "rest", False)
    as_ = nominal["paper", "AS"].metadata["result"]
    assert as_["took_off"] and not as_["fell"] and as_["status"] in ("ok", "not_at_rest")


def test_a_fall_exits_3_with_one_line_after_writing_its_outputs(
    tmp_path: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]
) -> None:
    """A 40 N s backward push at the touch-down fells the NAS jump (20 N s is enough)."""
    out = tmp_path / "run"  # type: ignore[operator]
    args = ["jump", "--arms", "off", "--push-at", "touchdown", "--push-impulse", "40"]
    code = main([*args, "--out", str(out), "--quiet"])
    assert code == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("armswing jump: fell: the robot fell at t = ")
    assert "(landing phase)" in err[0]
    assert (out / "log.parquet").is_file() and (out / "run.json").is_file()


def test_controller_profile_from_toml_and_its_errors(tmp_path: pytest.TempPathFactory) -> None:
    path = tmp_path / "jump.toml"  # type: ignore[operator]
    path.write_text('[jump]\nscenario = "NAS"\n[wbc]\nprofile = "paper"\nflight_posture = true\n')
    config = load_jump_config(path)
    assert config.controller == "paper" and config.controller_switches == {"flight_posture": True}
    assert (
        config.controller_profile.flight_posture and not config.controller_profile.landing_posture
    )
    path.write_text('[wbc]\nprofile = "mine"\n')
    with pytest.raises(Exception, match=r"'wbc.profile' must be one of \['paper', 'armswing'\]"):
        load_jump_config(path)
    path.write_text("[wbc]\nflight_torso = false\n")
    with pytest.raises(Exception, match=r"unknown key 'wbc.flight_torso'"):
        load_jump_config(path)


def test_a_wbc_gain_from_toml_is_recorded_and_changes_the_jump(
    nominal: dict[tuple[str, str], JumpOutcome], tmp_path: pytest.TempPathFactory
) -> None:
    import json

    path = tmp_path / "jump.toml"  # type: ignore[operator]
    path.write_text("[wbc.com]\nkp = 60.0\n[wbc.landing.torso_level]\nweight = 5.0\n")
    out = tmp_path / "run"  # type: ignore[operator]
    assert main(["jump", "--config", str(path), "--out", str(out), "--quiet"]) == 0
    meta = json.loads((out / "run.json").read_text())
    assert meta["config"]["wbc"] == {
        "com": {"kp": 60.0},
        "landing": {"torso_level": {"weight": 5.0}},
    }
    resolved = meta["config"]["wbc_resolved"]
    assert resolved["jumping"]["config"]["com"]["kp"] == 60.0
    assert resolved["landing"]["config"]["torso_level"]["weight"] == 5.0
    assert resolved["flight"]["config"]["torso_level"]["weight"] == 10.0  # the profile's
    default = nominal["armswing", "AS"].metadata["result"]
    assert meta["result"]["height_m"] != default["height_m"]
    assert meta["result"]["time_to_rest_s"] != default["time_to_rest_s"]


def test_an_unknown_wbc_key_fails_by_name(
    tmp_path: pytest.TempPathFactory, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "jump.toml"  # type: ignore[operator]
    path.write_text("[wbc.com]\nkq = 60.0\n")
    assert main(["jump", "--config", str(path), "--out", str(tmp_path / "x")]) == 2  # type: ignore[operator]
    err = capsys.readouterr().err
    assert "unknown key 'wbc.com.kq'; known keys are ['kd', 'kp', 'weight']" in err
    path.write_text("[wbc]\ncom_gain = 1.0\n")
    assert main(["jump", "--config", str(path), "--out", str(tmp_path / "x")]) == 2  # type: ignore[operator]
    assert "unknown key 'wbc.com_gain'" in capsys.readouterr().err


def test_every_tick_of_the_jumps_that_land_satisfies_the_qp_constraints(
    nominal: dict[tuple[str, str], JumpOutcome], purple: Robot
) -> None:
    """Dynamics (eq. 5), contact, friction, torque and hold residuals to 1e-6 at every tick,
    the commanded torques within the actuator model (built here from the robot config)
    before any clipping, and no fallback tick where the robot lands."""
    actuators = ActuatorModel(purple.limits)
    for key, outcome in nominal.items():
        residuals = outcome.residuals
        assert residuals is not None
        solved = ~outcome.log.column("fallback")
        for name in ("dynamics", "contact", "friction", "torque", "hold"):
            worst = float(np.max(residuals[name][solved]))
            assert worst < 1e-6, (key, name, worst)
        tau = np.column_stack([outcome.log.column(f"tau_cmd_{j}_nm") for j in purple.joint_names])
        qd = np.column_stack([outcome.log.column(f"qd_{j}_rad_s") for j in purple.joint_names])
        lower, upper = actuators.torque_bounds_nm(qd)
        excess = np.maximum(tau - upper, lower - tau)[solved]
        assert excess.max() <= 1e-6, key
        if not outcome.metadata["result"]["fell"]:
            assert solved.all(), key
