"""What the run loop knows of a planner is its interface (armswing.planning).

A toy planner, registered as ``toy`` beside ``fslip``, plans a straight-line CoM with a
constant pitch-momentum rate and fixed feet: no F-SLIP anywhere. A config naming it drives
a scripted jump on the physics-free mock backend, and every reference the run logs is the
toy plan's sample at the phase's plan time, placed at the feet (the CoM, its velocity,
the pitch momentum, the arms' swing angle), and run.json names the planner. A planner
that plans no series is refused for one; an unknown planner is refused with one line by
the config, its TOML file, the sweep factor and each command's ``--planner``.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from armswing.cli import main
from armswing.errors import ConfigError
from armswing.experiment.config import JumpConfig, load_jump_config
from armswing.experiment.run import JumpRun
from armswing.fslip.params import fslip_params_from_robot
from armswing.planning import PLANNERS, FlightSample, JumpPlan, PlanTarget, StanceSample
from armswing.robot.robot import Robot
from armswing.sim.mock_backend import MockBackend
from armswing.sweep.spec import cell_config, known_factors, sweep_spec_from_table
from armswing.wbc import PointReference
from scripted_flight import scripted_flight

NAMES_RE = re.escape(str(list(PLANNERS)))
CHOICES = ", ".join(repr(name) for name in PLANNERS)

CONFIG = JumpConfig(stand_s=0.02, crouch_s=0.05, settle_s=0.02, rest_dwell_s=0.02)
TAKEOFF_S, TOUCHDOWN_S, END_S = 0.3, 0.5, 0.9


def _point(x: float, z: float, vx: float = 0.0, vz: float = 0.0) -> PointReference:
    return PointReference(np.array([x, 0.0, z]), np.array([vx, 0.0, vz]), np.zeros(3))


@dataclass(frozen=True)
class ToyPlan:
    """A plan made by no model: the CoM on straight lines, the pitch momentum a ramp."""

    leg_length_standing_m: float
    planner: str = "toy"
    height_m: float = 0.1
    distance_m: float = 0.05
    arm_swing: bool = True
    takeoff_s: float = TAKEOFF_S
    touchdown_s: float = TOUCHDOWN_S
    end_s: float = END_S
    gravity_m_s2: float = 9.81

    @property
    def crouch_com_in_world_m(self) -> np.ndarray:
        return np.array([0.01, 0.42])

    @property
    def stance_foot_in_world_m(self) -> np.ndarray:
        return np.array([-0.03, 0.02])  # not where the feet are: the run moves the plan

    @property
    def landing_foot_in_world_m(self) -> np.ndarray:
        return np.array([0.05, 0.0])

    @property
    def takeoff_velocity_in_world_m_s(self) -> np.ndarray:
        return np.array([0.2, 0.4])

    @property
    def iterations(self) -> dict[str, int]:
        return {}

    def push_off(self, t_s: float) -> StanceSample:
        t = min(max(t_s, 0.0), TAKEOFF_S)
        return StanceSample(
            com=_point(0.01 + 0.2 * t, 0.42 + 0.4 * t, 0.2, 0.4),
            pitch_momentum_nms=0.5 * t,
            pitch_momentum_rate_nm=0.5,
            swing_angle_rad=0.25 * t,
            leg_extension=t / TAKEOFF_S,
        )

    def flight(self, t_s: float) -> FlightSample:
        s = t_s - TAKEOFF_S
        foot = [_point(0.02, -0.40), _point(0.02, -0.40)]
        return FlightSample(
            com=_point(0.07 + 0.2 * s, 0.54 + 0.4 * s - 4.905 * s * s),
            feet_from_com=(foot[0], foot[1]),
        )

    def landing(self, t_s: float) -> StanceSample:
        t = min(max(t_s, TOUCHDOWN_S), END_S)
        return StanceSample(
            com=_point(0.05 + 0.01 * (t - TOUCHDOWN_S), 0.40),
            pitch_momentum_nms=-0.2,
            pitch_momentum_rate_nm=0.0,
            swing_angle_rad=-0.05,
            leg_extension=1.0,
        )

    def to_json(self) -> dict[str, Any]:
        return {"toy": True}

    def save(self, path: str | Path) -> Path:
        Path(path).write_text(json.dumps(self.to_json()))
        return Path(path)

    def plot(self, path: str | Path) -> Path:
        Path(path).write_bytes(b"toy")
        return Path(path)

    def summary(self) -> str:
        return "a toy plan"


class ToyPlanner:
    name = "toy"
    plans_series = False

    def plan(self, target: PlanTarget) -> JumpPlan:
        params = fslip_params_from_robot(target.robot)  # only the robot's leg, for the gains
        return ToyPlan(params.leg_length_standing_m, arm_swing=target.arm_swing)

    def series(self, target: PlanTarget) -> Any:
        raise AssertionError("the toy plans no series")


@pytest.fixture
def toy(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(PLANNERS, "toy", ToyPlanner())  # type: ignore[index]


def test_the_toy_plan_satisfies_the_interface(purple: Robot) -> None:
    assert isinstance(ToyPlanner().plan(PlanTarget(purple, 0.1, 0.05)), JumpPlan)


def test_the_run_tracks_whatever_plan_the_config_names(toy: None, purple: Robot) -> None:
    config = CONFIG.with_overrides(planner="toy")
    plan, takeoff, touchdown, contacts = scripted_flight(config, purple)
    assert isinstance(plan, ToyPlan)  # made by the registry's toy, by the config's name
    run = JumpRun(config, backend=MockBackend(purple, foot_contacts=contacts))
    outcome = run.run()
    log, meta = outcome.log, outcome.metadata
    assert meta["config"]["planner"] == "toy" and meta["plan"]["planner"] == "toy"
    assert meta["plan"]["toy"] is True  # the plan's own record
    assert meta["result"]["phase_switch_times_s"]["flight"] == pytest.approx(takeoff, abs=1e-9)
    t, phase = log.column("time_s"), log.column("phase")
    ref_x, ref_z = log.column("ref_com_x_m"), log.column("ref_com_z_m")
    ref_h, ref_theta = log.column("ref_hg_pitch_n_m_s"), log.column("ref_flywheel_rad")
    ctx = run.ctx
    feet_x = 0.5 * (log.column("foot_left_x_m")[0] + log.column("foot_right_x_m")[0])
    assert ctx.jump_offset_m[0] == pytest.approx(feet_x + 0.03, abs=1e-12)
    # The push-off: the toy's CoM placed at the feet, its momentum and swing angle.
    jumping = np.flatnonzero(phase == "jumping")
    assert len(jumping) > 200
    for i in jumping:
        sample = plan.push_off(t[i] - run.t_jump_s)
        dx, dz = ctx.jump_offset_m
        assert ref_x[i] == pytest.approx(sample.com.position_m[0] + dx, abs=1e-12)
        assert ref_z[i] == pytest.approx(sample.com.position_m[2] + dz, abs=1e-12)
        assert ref_h[i] == pytest.approx(sample.pitch_momentum_nms, abs=1e-12)
        assert ref_theta[i] == pytest.approx(sample.swing_angle_rad, abs=1e-12)
    assert ref_h[jumping].max() == pytest.approx(0.5 * TAKEOFF_S, abs=2e-3)
    # The crouch ends at the toy's crouch CoM, placed at the feet.
    crouch_end = jumping[0] - 1
    assert ref_x[crouch_end] == pytest.approx(0.01 + ctx.jump_offset_m[0], abs=1e-12)
    # The landing: the toy's landing CoM placed at the landing feet, re-timed at the
    # measured touch-down.
    landing = np.flatnonzero((phase == "landing") & (t >= touchdown - 1e-9))
    assert len(landing) > 20
    for i in landing:
        sample = plan.landing(TOUCHDOWN_S + (t[i] - ctx.t_touchdown_s))
        assert ref_x[i] == pytest.approx(sample.com.position_m[0] + ctx.landing_offset_m[0])
        assert ref_h[i] == -0.2 and ref_theta[i] == -0.05
    assert ctx.t_touchdown_s == pytest.approx(touchdown, abs=1e-9)


def test_a_planner_without_series_is_refused_for_one(toy: None) -> None:
    with pytest.raises(ConfigError, match=r"the planner 'toy' plans no jump series; .*\['fslip'"):
        JumpConfig(planner="toy", jump_count=2)


def test_an_unknown_planner_is_refused_by_the_config_and_its_file(tmp_path: Path) -> None:
    with pytest.raises(
        ConfigError, match=rf"^jump config field 'planner' must be one of {NAMES_RE}, got 'nope'$"
    ):
        JumpConfig(planner="nope")
    path = tmp_path / "jump.toml"
    path.write_text('[jump]\nplanner = "nope"\n')
    with pytest.raises(ConfigError) as error:
        load_jump_config(path)
    assert str(error.value) == (
        f"{path}: jump config field 'planner' must be one of {list(PLANNERS)}, got 'nope'"
    )
    path.write_text('[jump]\nplanner = "fslip"\n[planner]\njump_knots = 12\n')
    config = load_jump_config(path)
    assert config.planner == "fslip" and config.planner_settings.jump_knots == 12


def test_planner_is_a_sweep_factor_checked_against_the_registry(toy: None) -> None:
    assert "planner" in known_factors()
    cell = cell_config(JumpConfig(), {"planner": "toy", "planner.jump_knots": 12}, "NAS", None)
    assert cell.planner == "toy" and cell.planner_settings.jump_knots == 12
    spec = {"sweep": {"name": "p"}, "factors": {"planner": ["fslip", "nope"]}}
    with pytest.raises(ConfigError) as error:
        sweep_spec_from_table(spec, "spec.toml")
    message = str(error.value)
    assert message == (
        f"spec.toml: 'factors.planner' value must be one of {list(PLANNERS)}, got 'nope'"
    )
    assert list(PLANNERS)[-1] == "toy"
    assert "\n" not in message


@pytest.mark.parametrize("command", ["plan", "jump", "compare", "hop"])
def test_each_command_offers_the_registrys_planners(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--planner", "nope", "--out", "x"])
    assert exit_info.value.code == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        f"armswing {command}: --planner: invalid choice: 'nope' (choose from {CHOICES}); "
        f"see 'armswing {command} --help'"
    ]


class _StopError(Exception):
    pass


def test_the_planner_option_reaches_the_config(
    toy: None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``--planner`` sets the config's planner for jump and hop (default: the config's),
    and every run of compare."""
    from armswing.cli import build_parser
    from armswing.cli.jump import config_from_args

    for command in ("jump", "hop"):
        args = build_parser().parse_args([command, "--planner", "toy", "--out", "x"])
        assert config_from_args(args).planner == "toy"
        assert config_from_args(build_parser().parse_args([command, "--out", "x"])).planner == (
            "fslip"
        )
    seen: list[JumpConfig] = []

    def capture(config: JumpConfig, *args: Any, **kwargs: Any) -> Any:
        seen.append(config)
        raise _StopError

    monkeypatch.setattr("armswing.experiment.runner.run_config_to_dir", capture)
    argv = ["compare", "--planner", "toy", "--out", str(tmp_path / "c"), "--quiet"]
    with pytest.raises(_StopError):
        main([*argv, "--no-ablation", "--seeds", "0"])
    assert [c.planner for c in seen] == ["toy"]


def test_armswing_plan_plans_with_the_named_planner(
    toy: None, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan"
    assert main(["plan", "--planner", "toy", "--out", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[0] == "a toy plan"
    assert json.loads((out / "plan.json").read_text()) == {"toy": True}
    assert (out / "plan.png").read_bytes() == b"toy"


def test_a_run_json_from_before_the_planners_still_reads() -> None:
    """Its config's ``planner`` was the settings table: read as the F-SLIP planner's
    settings."""
    old = JumpConfig(planner_overrides={"jump_knots": 12}).to_dict()
    old["planner"] = old.pop("planner_overrides")
    config = JumpConfig.from_dict(old)
    assert config.planner == "fslip" and config.planner_settings.jump_knots == 12
