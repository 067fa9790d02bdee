"""The legs' speed limits in the plan (docs/paper-notes.md, "Leg speed limits").

The path model is checked against the robot itself (finite differences of the leg length,
the sole Jacobian), and the planned stances are re-evaluated knot by knot in NumPy:
every leg joint's speed ``w = c r_dot / rho(r)`` within ``f w0``, the leg force within the
torque-speed curve. A limit set by the test makes the plan meet it with equality, so a
row that is off by a factor (a lost path rate, the curve's knee in the wrong place) fails.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from armswing.errors import InfeasibleJumpError
from armswing.fslip import FslipParams, JumpPlanner, JumpTarget, Plan, fslip_params_from_robot
from armswing.fslip.params import LegSpeedLimits, leg_length_m, leg_speed_limits
from armswing.fslip.plan import StanceTrajectory
from armswing.robot.robot import Robot

MINI_TARGET = JumpTarget(height_m=0.08, distance_m=0.05)


def _knots(plan: Plan, tr: StanceTrajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leg length r, its rate r_dot and the leg force F at the knots (the landing's first
    knot is the touch-down, whose yield the jumping program bounds)."""
    rel = tr.com_position_in_world_m - tr.cop_in_world_m
    if tr.phase == "landing":  # the touch-down leg: from the landing feet's midpoint
        rel[0] = tr.com_position_in_world_m[0] - tr.feet_midpoint_in_world_m
    vel = tr.com_velocity_in_world_m_s
    r = np.hypot(rel[:, 0], rel[:, 1])
    r_dot = (rel[:, 0] * vel[:, 0] + rel[:, 1] * vel[:, 1]) / r
    return r, r_dot, tr.leg_force_n


def _use(plan: Plan, tr: StanceTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """Per joint and knot: the planned joint speed over ``f w0`` (extension and yield),
    and ``a(r) F`` over the torque the (speed-scaled) torque-speed curve leaves."""
    limits = plan.params.leg_speed
    assert limits is not None
    r, r_dot, force = _knots(plan, tr)
    rho = limits.extension_rate_m(r)
    f = plan.settings.joint_speed_fraction
    speed, torque = [], []
    for j in limits.joints:
        w0 = f * j.no_load_speed_rad_s
        w = j.path_rate_rad * r_dot / rho
        speed.append(np.abs(w) / w0)
        span = max((1.0 - j.torque_speed_knee) * w0, 1e-12)
        fraction = np.clip((w0 - np.maximum(w, 0.0)) / span, 1e-12, 1.0)
        torque.append(
            np.polyval(j.torque_per_force_poly, r) * force / (j.peak_torque_nm * fraction)
        )
    return np.array(speed), np.array(torque)


@pytest.fixture(scope="module")
def mini_params(minibiped: Robot) -> FslipParams:
    return fslip_params_from_robot(minibiped)


def test_path_model_matches_the_robot(minibiped: Robot) -> None:
    """rho(r) and a(r) at postures between the fit's samples agree with the robot's own
    leg length (finite differences) and sole Jacobian, within the fit error."""
    limits = leg_speed_limits(minibiped)
    assert limits.fit_error < 0.05
    crouch, extended = minibiped.posture("crouch"), minibiped.posture("extended")

    def at(s: float) -> np.ndarray:
        q = crouch.copy()
        q[7:] = crouch[7:] + s * (extended - crouch)[7:]
        return q

    rho_max = float(np.max(limits.extension_rate_m(np.linspace(0.37, 0.47, 50))))
    for s in (0.137, 0.41, 0.66, 0.83):
        r = leg_length_m(minibiped, at(s))
        fd = (leg_length_m(minibiped, at(s + 1e-5)) - leg_length_m(minibiped, at(s - 1e-5))) / 2e-5
        assert abs(float(limits.extension_rate_m(r)) - fd) < 0.05 * rho_max, s
    knee = next(j for j in limits.joints if "knee" in j.name)
    assert knee.path_rate_rad == pytest.approx(1.5)  # 1.6 rad crouched, 0.1 extended
    assert knee.no_load_speed_rad_s == 25.0 and knee.torque_speed_knee == 0.6


def test_knee_torque_per_force_is_its_moment_arm(purple: Robot) -> None:
    """A vertical force F shared by the two soles loads each knee (axis along y) with
    ``F / 2`` times the horizontal distance from the knee's axis to its sole frame."""
    limits = leg_speed_limits(purple)
    knee = next(j for j in limits.joints if "knee" in j.name)
    crouch, extended = purple.posture("crouch"), purple.posture("extended")
    model = purple.model
    data = model.createData()
    knee_joint = model.getJointId(knee.name)
    sole = purple.foot_frame_ids[0]  # the left sole: the knee is the left knee
    for s in (0.0, 0.35, 0.7, 1.0):
        q = crouch.copy()
        q[7:] = crouch[7:] + s * (extended - crouch)[7:]
        pin.framesForwardKinematics(model, data, q)
        arm_m = abs(data.oMi[knee_joint].translation[0] - data.oMf[sole].translation[0])
        r = leg_length_m(purple, q)
        assert float(np.polyval(knee.torque_per_force_poly, r)) == pytest.approx(
            0.5 * arm_m, rel=2e-3
        )


def test_minibiped_plan_keeps_every_leg_joint_within_its_curve(mini_params: FslipParams) -> None:
    """The 0.08 m jump of the speed-limited biped is planned onto its limits: the busiest
    joint meets its torque-speed curve (to the solver's tolerance) and none goes beyond."""
    plan = JumpPlanner(mini_params).plan(MINI_TARGET, arm_swing=True)
    for tr in (plan.jumping, plan.landing):
        speed, torque = _use(plan, tr)
        assert speed.max() <= 1.0 + 1e-6 and torque.max() <= 1.0 + 1e-6
    assert _use(plan, plan.jumping)[1].max() == pytest.approx(1.0, abs=1e-5)
    # Take-off on a bent leg: the extended leg could not rise at the take-off speed.
    assert plan.flight.leg_length_m < mini_params.leg_length_extended_m - 0.01


def test_a_set_knee_speed_binds_in_purples_plan(params: FslipParams) -> None:
    """Purple's knee limited to 24 rad/s (full torque throughout, so a pure speed limit):
    the plan's fastest knee knot (the touch-down's yield, faster than the take-off as it
    lands lower) runs at exactly f * 24 rad/s."""
    assert params.leg_speed is not None
    joints = tuple(
        dataclasses.replace(j, no_load_speed_rad_s=24.0, torque_speed_knee=1.0)
        if "knee" in j.name
        else j
        for j in params.leg_speed.joints
    )
    slow = dataclasses.replace(
        params, leg_speed=dataclasses.replace(params.leg_speed, joints=joints)
    )
    plan = JumpPlanner(slow).plan(JumpTarget(0.15, 0.10), arm_swing=False)
    knee = next(i for i, j in enumerate(joints) if "knee" in j.name)
    use = np.concatenate([_use(plan, tr)[0][knee] for tr in (plan.jumping, plan.landing)])
    assert use.max() == pytest.approx(1.0, abs=1e-5)
    assert plan.flight.leg_length_m < params.leg_length_extended_m - 0.01


def test_unreachable_height_is_refused_naming_the_speed_limit(mini_params: FslipParams) -> None:
    """0.12 m is within the biped's force bound but beyond its knees' speed: the planner
    refuses it, and says which limit stops it."""
    with pytest.raises(InfeasibleJumpError, match="out of reach of the legs' joint speeds"):
        JumpPlanner(mini_params).plan(JumpTarget(0.12, 0.05), arm_swing=True)


def test_max_height_is_the_edge_of_feasibility(mini_params: FslipParams) -> None:
    planner = JumpPlanner(mini_params)
    top = planner.max_height_m(0.05, arm_swing=False, tol_m=2e-3)
    assert 0.05 < top < 0.12
    planner.plan(JumpTarget(top, 0.05), arm_swing=False)  # the bisection's feasible end
    with pytest.raises(InfeasibleJumpError):
        planner.plan(JumpTarget(top + 4e-3, 0.05), arm_swing=False)


def test_leg_speed_limits_round_trip_through_plan_json(
    mini_params: FslipParams, tmp_path: object
) -> None:
    plan = JumpPlanner(mini_params).plan(MINI_TARGET, arm_swing=False)
    path = tmp_path / "plan.json"  # type: ignore[operator]
    plan.save(path)
    loaded = Plan.load(path)
    assert loaded.params == plan.params
    assert isinstance(loaded.params.leg_speed, LegSpeedLimits)


def test_robot_reach_prints_what_the_planner_plans(capsys: pytest.CaptureFixture[str]) -> None:
    """``armswing robot reach``: Romeo's hip pitch and ankles (2.1 rad/s in its URDF) bound
    its jump to about 1.4 cm, far below its 5.1 cm force bound; the printed heights are
    the bisection's, and a jump 4 mm above them is refused."""
    from armswing.cli import main
    from armswing.robot.robot import load_robot

    assert main(["robot", "reach", "--robot", "romeo"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "force bound 0.051 m" in lines[0]
    heights = [float(line.split(":")[1].split()[0]) for line in lines[1:]]
    planner = JumpPlanner(fslip_params_from_robot(load_robot("romeo")))
    for height, arms in zip(heights, (True, False), strict=True):
        assert 0.005 < height < 0.03
        planner.plan(JumpTarget(height - 1e-3, 0.0), arm_swing=arms)
        with pytest.raises(InfeasibleJumpError, match="joint speeds"):
            planner.plan(JumpTarget(height + 4e-3, 0.0), arm_swing=arms)
