"""Time one full control tick of the whole-body controller, against placo's DynamicsSolver.

A tick is: RobotState update at the measured (q, v), the compiled build of the
equality-reduced QP, its solution (daqp, or the unconstrained minimizer when no constraint
is active) and the torques. Two scenarios, both on states recorded from MuJoCo closed loops
of Purple:

- standing: the standing task set (CoM, torso level, posture; both feet in contact), where
  no inequality is active;
- pushoff: the jumping controller from the crouch with a CoM acceleration demand of
  PUSHOFF_ACCELERATION_M_S2 for 100 ticks: daqp is needed at every tick, with about ten
  inequalities (torque limits, friction) active, the tick where solvers slow down. The JSON
  gives the fraction of ticks that called daqp (``*_daqp_call_fraction``).

Both sides are timed in alternating rounds (``--rounds``) and each figure is the median
over the rounds, so that a drift of the machine's speed hits both alike.

placo pins its own Pinocchio, so its side runs in a separate virtual environment
(``--placo-venv``, default ``.bench-venv`` at the repository root, created with
``python3 -m venv`` + ``pip install placo`` if missing) as a subprocess on the same URDF,
the same recorded states and the same task set (CoM, torso orientation, joints; planar
contacts on both soles; torque limits). If placo cannot be installed or run, the JSON
carries the error instead of its numbers.

Usage: ``python benchmarks/bench_wbc.py --json`` prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from armswing.robot.robot import Robot, load_robot
from armswing.sim import MujocoBackend, Push, standing_on_ground
from armswing.wbc import (
    JumpingController,
    PhaseController,
    PointReference,
    References,
    RobotState,
    StandingController,
)
from armswing.wbc.qp import WholeBodyQp
from armswing.wbc.solvers import ACTIVE_SET_HELD, SOLVERS, UNCONSTRAINED

ROOT = Path(__file__).resolve().parent.parent
PUSHOFF_ACCELERATION_M_S2 = np.array([15.0, 0.0, 40.0])
"""Push-off demand from the crouch: with it daqp is needed at every tick, with ~10 of the
reduced QP's inequalities active (torque limits and friction), as at a jump's take-off."""

PLACO_SIDE = r"""
import json, sys, time
import numpy as np
import placo
urdf, states_path, out_path = sys.argv[1:4]
data = np.load(states_path)
robot = placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)
out = {}
for scenario in ("standing", "pushoff"):
    solver = placo.DynamicsSolver(robot)
    solver.enable_torque_limits(True)
    solver.mask_fbase(False)
    solver.dt = 0.001
    Q, V = data[scenario + "_q"], data[scenario + "_v"]
    robot.state.q = Q[0].copy(); robot.state.qd = V[0].copy(); robot.update_kinematics()
    feet = []
    for frame in data["foot_frames"]:
        task = solver.add_frame_task(str(frame), robot.get_T_world_frame(str(frame)))
        task.configure(str(frame), "hard", 1.0, 1.0)
        contact = solver.add_planar_contact(task)
        contact.length, contact.width = float(data["sole_length"]), float(data["sole_width"])
        contact.mu = float(data["mu"])
        feet.append(contact)
    com = solver.add_com_task(robot.com_world())
    com.configure("com", "soft", 100.0)
    com.kp, com.kd = 150.0, 25.0
    if scenario == "pushoff":  # the same CoM reference as armswing's: p0, 0, a_pushoff
        com.dtarget_world = np.zeros(3)
        com.ddtarget_world = data["pushoff_acceleration"]
    torso = solver.add_orientation_task(str(data["torso_frame"]), np.eye(3))
    torso.configure("torso", "soft", 30.0)
    joints = solver.add_joints_task()
    joints.set_joints({str(n): float(a) for n, a in zip(data["joint_names"], data["posture"])})
    joints.configure("posture", "soft", 0.1)
    times = []
    ok = True
    for q, v in zip(Q, V):
        t0 = time.perf_counter()
        robot.state.q = q; robot.state.qd = v
        robot.update_kinematics()
        result = solver.solve(False)
        times.append(time.perf_counter() - t0)
        ok = ok and bool(result.success)
    times = np.array(times[10:]) * 1e6
    out[scenario] = {"median_us": float(np.median(times)), "p99_us": float(np.percentile(times, 99)),
                     "success": ok}
json.dump(out, open(out_path, "w"))
"""


def _record(robot: Robot, scenario: str, n_ticks: int) -> tuple[PhaseController, list, list]:
    """Run the scenario's closed loop in MuJoCo; returns the controller and the (q, v) seen."""
    sim = MujocoBackend(robot)
    posture = "standing" if scenario == "standing" else "crouch"
    obs = sim.reset(standing_on_ground(robot.posture(posture)))
    controller: PhaseController
    if scenario == "standing":
        controller = StandingController(robot)
        references = References()
    else:
        controller = JumpingController(robot)
        com0 = RobotState(robot, obs.q, obs.v).com_position_in_world_m
        references = References(com=PointReference(com0, np.zeros(3), PUSHOFF_ACCELERATION_M_S2))
    state = RobotState(robot)
    qs, vs = [], []
    for _ in range(n_ticks):
        qs.append(obs.q)
        vs.append(obs.v)
        state.update(obs.q, obs.v)
        obs = sim.step(controller.compute(state, references).torques_nm)
    return controller, qs, vs


def _time_ticks(
    robot: Robot, controller: PhaseController, qs: list, vs: list, references: References
) -> dict[str, float]:
    controller.reset()
    state = RobotState(robot)
    times = []
    statuses = []
    solver_calls = 0
    for q, v in zip(qs, vs, strict=True):
        t0 = time.perf_counter()
        state.update(q, v)
        solution = controller.compute(state, references)
        times.append(time.perf_counter() - t0)
        statuses.append(solution.ok)
        solver_calls += solution.solver_status not in (UNCONSTRAINED, ACTIVE_SET_HELD)
    t = np.array(times[10:]) * 1e6
    return {
        "median_us": float(np.median(t)),
        "p99_us": float(np.percentile(t, 99)),
        "all_optimal": bool(all(statuses)),
        "daqp_call_fraction": solver_calls / len(qs),
    }


def _solver_comparison(
    robot: Robot, controller: PhaseController, qs: list, vs: list, references: References
) -> dict[str, float]:
    """Median/p99 solve time and worst residual of each solver on the same full problems."""
    controller.reset()
    problems = []
    for q, v in zip(qs, vs, strict=True):
        state = RobotState(robot, q, v)
        problems.append(controller.qp.build(state, controller.tasks, (True, True)))
        controller.compute(state, references)
    out: dict[str, float] = {}
    for name in SOLVERS:
        qp = WholeBodyQp(robot, controller.config, solver=name)
        times, worst = [], 0.0
        for p in problems:
            t0 = time.perf_counter()
            _, solution = qp.solve(p)
            times.append(time.perf_counter() - t0)
            if solution is None:
                worst = float("inf")
                continue
            worst = max(worst, max(qp.residuals(p, solution).values()))
        t = np.array(times[10:]) * 1e6
        out[f"{name}_solve_median_us"] = float(np.median(t))
        out[f"{name}_solve_p99_us"] = float(np.percentile(t, 99))
        out[f"{name}_max_residual"] = worst
    return out


def _placo(robot: Robot, recorded: dict, venv: Path) -> dict:
    python = venv / "bin" / "python"
    try:
        if not python.exists():
            subprocess.run(
                [sys.executable, "-m", "venv", str(venv)],
                check=True,
                capture_output=True,
                text=True,
            )
            subprocess.run(
                [str(python), "-m", "pip", "install", "-q", "placo"],
                check=True,
                capture_output=True,
                text=True,
            )
        with tempfile.TemporaryDirectory() as tmp:
            script = Path(tmp) / "placo_side.py"
            script.write_text(PLACO_SIDE)
            states = Path(tmp) / "states.npz"
            corners = robot.config.corners_in_foot_m
            np.savez(
                states,
                foot_frames=np.array(robot.config.foot_frames),
                torso_frame=np.array(robot.config.torso_frame),
                joint_names=np.array(robot.joint_names),
                posture=robot.posture("standing")[7:],
                sole_length=np.ptp(corners[:, 0]),
                sole_width=np.ptp(corners[:, 1]),
                mu=robot.config.friction,
                pushoff_acceleration=PUSHOFF_ACCELERATION_M_S2,
                **recorded,
            )
            out_path = Path(tmp) / "out.json"
            run = subprocess.run(
                [
                    str(python),
                    str(script),
                    str(robot.config.model_path),
                    str(states),
                    str(out_path),
                ],
                capture_output=True,
                text=True,
                timeout=600,
            )
            if run.returncode != 0:
                tail = (run.stderr or run.stdout).strip().splitlines()[-3:]
                return {"error": f"placo side exited {run.returncode}: {' | '.join(tail)}"}
            return json.loads(out_path.read_text())
    except subprocess.CalledProcessError as e:
        return {"error": f"{' '.join(map(str, e.cmd))} failed: {(e.stderr or '').strip()[-300:]}"}
    except Exception as e:
        return {"error": f"{type(e).__name__}: {e}"}


def closed_loop_figures(robot: Robot) -> dict[str, float]:
    """Standing drift and slip (10 s), 5 N s push recovery, CoM sinusoid RMS (3 s), in MuJoCo."""
    out: dict[str, float] = {}

    def run(duration_s: float, push: Push | None, sinusoid: bool) -> dict[str, float]:
        sim = MujocoBackend(robot)
        obs = sim.reset(standing_on_ground(robot.posture("standing")))
        if push is not None:
            sim.add_push(push)
        controller = StandingController(robot)
        state = RobotState(robot, obs.q, obs.v)
        com0 = state.com_position_in_world_m.copy()
        feet0 = [state.frame_placement_in_world(f).translation.copy() for f in robot.foot_frame_ids]
        base0 = obs.q[:3].copy()
        errors, com_x = [], []
        for _ in range(round(duration_s / sim.control_dt_s)):
            state.update(obs.q, obs.v)
            refs = References()
            if sinusoid:
                w, a, t = 2 * np.pi, 0.03, obs.time_s
                ez = np.array([0.0, 0.0, 1.0])
                refs = References(
                    com=PointReference(
                        com0 + a * np.sin(w * t) * ez,
                        a * w * np.cos(w * t) * ez,
                        -a * w * w * np.sin(w * t) * ez,
                    )
                )
                assert refs.com is not None
                errors.append(np.linalg.norm(state.com_position_in_world_m - refs.com.position_m))
            com_x.append(state.com_position_in_world_m[0] - com0[0])
            obs = sim.step(controller.compute(state, refs).torques_nm)
        state.update(obs.q, obs.v)
        slip = max(
            np.linalg.norm((state.frame_placement_in_world(f).translation - p0)[:2])
            for f, p0 in zip(robot.foot_frame_ids, feet0, strict=True)
        )
        return {
            "base_drift_m": float(np.linalg.norm(obs.q[:3] - base0)),
            "foot_slip_xy_m": float(slip),
            "com_rms_m": float(np.sqrt(np.mean(np.square(errors)))) if errors else 0.0,
            "com_max_forward_m": float(max(com_x)),
            "com_final_error_m": float(np.linalg.norm(state.com_position_in_world_m - com0)),
            "com_final_speed_m_s": float(np.linalg.norm(state.com_velocity_in_world_m_s)),
            "events": float(len(controller.events)),
        }

    for name, duration, push, sinusoid in (
        ("standing_10s", 10.0, None, False),
        ("push_5ns", 3.0, Push(np.array([50.0, 0.0, 0.0]), 0.2, 0.1), False),
        ("sinusoid_3cm_1hz", 3.0, None, True),
    ):
        for key, value in run(duration, push, sinusoid).items():
            out[f"{name}_{key}"] = value
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--ticks", type=int, default=1000, help="standing ticks timed")
    parser.add_argument("--pushoff-ticks", type=int, default=100, help="push-off ticks timed")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds of both sides")
    parser.add_argument("--placo-venv", type=Path, default=ROOT / ".bench-venv")
    parser.add_argument(
        "--closed-loop",
        action="store_true",
        help="print the closed-loop figures (drift, push, sinusoid) instead",
    )
    args = parser.parse_args(argv)
    robot = load_robot()
    if args.closed_loop:
        print(json.dumps(closed_loop_figures(robot)))
        return
    result: dict = {"rounds": args.rounds}
    recorded = {}
    scenarios = {}
    for scenario, n in (("standing", args.ticks), ("pushoff", args.pushoff_ticks)):
        controller, qs, vs = _record(robot, scenario, n)
        references = (
            References()
            if scenario == "standing"
            else References(
                com=PointReference(
                    RobotState(robot, qs[0], vs[0]).com_position_in_world_m,
                    np.zeros(3),
                    PUSHOFF_ACCELERATION_M_S2,
                )
            )
        )
        scenarios[scenario] = (controller, qs, vs, references)
        prefix = "" if scenario == "standing" else "pushoff_"
        for key, value in _solver_comparison(robot, controller, qs, vs, references).items():
            result[f"{prefix}{key}"] = value
        recorded[f"{scenario}_q"] = np.array(qs)
        recorded[f"{scenario}_v"] = np.array(vs)
    # Alternate rounds of armswing and placo, so that both see the same machine (its speed
    # drifts over seconds on a shared host); each figure is the median over the rounds.
    rounds: dict[str, list] = {}
    for _ in range(args.rounds):
        for scenario, (controller, qs, vs, references) in scenarios.items():
            ours = _time_ticks(robot, controller, qs, vs, references)
            prefix = "" if scenario == "standing" else "pushoff_"
            for key in ("median_us", "p99_us", "all_optimal", "daqp_call_fraction"):
                rounds.setdefault(f"{prefix}armswing_{key}", []).append(ours[key])
        placo = _placo(robot, recorded, args.placo_venv)
        for scenario, prefix in (("standing", ""), ("pushoff", "pushoff_")):
            if "error" in placo:
                result["placo_error"] = placo["error"]
                continue
            side = placo[scenario]
            rounds.setdefault(f"{prefix}placo_median_us", []).append(side["median_us"])
            rounds.setdefault(f"{prefix}placo_p99_us", []).append(side["p99_us"])
            rounds.setdefault(f"{prefix}placo_success", []).append(side["success"])
            rounds.setdefault(f"{prefix}ratio", []).append(
                rounds[f"{prefix}armswing_median_us"][-1] / side["median_us"]
            )
    for prefix in ("", "pushoff_"):
        result[f"{prefix}armswing_tick_median_us"] = float(
            np.median(rounds[f"{prefix}armswing_median_us"])
        )
        result[f"{prefix}armswing_tick_p99_us"] = float(
            np.median(rounds[f"{prefix}armswing_p99_us"])
        )
        result[f"{prefix}armswing_all_optimal"] = all(rounds[f"{prefix}armswing_all_optimal"])
        result[f"{prefix}armswing_daqp_call_fraction"] = rounds[
            f"{prefix}armswing_daqp_call_fraction"
        ][0]
        if "placo_error" in result:
            for key in ("placo_tick_median_us", "placo_tick_p99_us", "ratio_median"):
                result[f"{prefix}{key}"] = None
            continue
        result[f"{prefix}placo_tick_median_us"] = float(
            np.median(rounds[f"{prefix}placo_median_us"])
        )
        result[f"{prefix}placo_tick_p99_us"] = float(np.median(rounds[f"{prefix}placo_p99_us"]))
        result[f"{prefix}placo_success"] = all(rounds[f"{prefix}placo_success"])
        result[f"{prefix}ratio_median"] = float(np.median(rounds[f"{prefix}ratio"]))
        result[f"{prefix}ratio_median_per_round"] = [round(r, 3) for r in rounds[f"{prefix}ratio"]]
    if not args.json:
        for key, value in result.items():
            print(f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
