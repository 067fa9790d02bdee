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

Then the jump replay (``replay_*``, ``forced_*``, ``floor_*``; alone with ``--replay-only``,
which needs no placo):

- replay: one closed-loop AS and one NAS jump (``JumpRun``, all phases: stand, crouch,
  jumping, flight, landing) are run once, recording per tick what the controller received
  (phase, state q and v, references, contact set, release flag) and the torques it gave.
  Every tick is then replayed through fresh controllers of the same phases, in order, and
  timed tick by tick with ``time.perf_counter_ns`` around the ``RobotState`` update plus
  ``compute``. Per tick the path that solved it is counted (``replay_solved_by``:
  ``unconstrained`` and ``active_set_held``, the compiled tick's KKT shortcuts without a
  solver call; ``daqp``; ``daqp_cold_retry``; ``released``, the take-off's infeasible stance
  QP solved with the feet released; ``failed``, the hold fallback). Figures: median, p99 and
  max over all ticks of both jumps (``replay_tick_*``), per phase (``replay_<phase>_*``) and
  per scenario (``replay_as_tick_*``, ``replay_nas_tick_*``). The replayed torques are
  checked against the run's (``replay_max_tau_diff_vs_run_nm``, 0: the replay is the run).
- forced: the same replay with the shortcuts off. The source has no switch for them, so the
  benchmark's ``_ForcedQp`` runs the same compiled tick with the solver reset before every
  tick (no warm start, no kept elimination basis, no active-set guess) and calls daqp on
  every tick whatever the KKT checks found (they still run, inside ``tick_qp``, and are
  part of the forced time). ``forced_max_tau_diff_vs_replay_nm``: the same QP's solution.
- floor: ``pin.computeAllTerms`` + ``pin.updateFramePlacements`` alone at every replayed
  state, with the same timer (``floor_us``, the median; ``replay_tick_median_over_floor``).

Each replay figure is the median over ``--rounds`` alternating rounds of replay, forced
replay and floor; ``*_tick_max_us_any_round`` and ``*_tick_max_at`` give the worst tick of
all rounds and where it was. On a shared host a tick's time includes whatever preempted
it: ``*_best_of_rounds`` give the median, p99 and max over the ticks of each tick's
shortest time over the rounds (the tick's own cost, with one-off preemptions taken out as
far as the rounds allow), and ``floor_p99_us`` / ``floor_max_us`` show the host's noise on a
computation that never varies in its work. placo on the same QP (``same_qp_max_tau_diff_nm``,
``replay_ratio_median``) is not done: those keys are null, ``same_qp_note`` says why.

Usage: ``python benchmarks/bench_wbc.py --json`` prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.robot.robot import Robot, load_robot
from armswing.sim import MujocoBackend, Push, standing_on_ground
from armswing.wbc import (
    CONTROLLER_PHASES,
    RELEASED,
    SOLVED_STATUSES,
    ContactSet,
    JumpingController,
    PhaseController,
    PointReference,
    References,
    RobotState,
    StandingController,
    WbcSolution,
)
from armswing.wbc.kernels import expand_with_torques, tick_qp
from armswing.wbc.qp import WholeBodyQp
from armswing.wbc.solvers import ACTIVE_SET_HELD, SOLVERS, UNCONSTRAINED, DaqpSolver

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


# --------------------------------------------------------------------------- replay
REPLAY_SCENARIOS = ("AS", "NAS")
REPLAY_PHASES = ("stand", "crouch", "jumping", "flight", "landing")
SOLVE_PATHS = (
    "unconstrained",
    "active_set_held",
    "daqp",
    "daqp_cold_retry",
    "released",
    "failed",
)
"""How a tick was solved: no constraint active (no solver call); the last tick's active set
holds (no solver call); daqp; daqp failed warm and succeeded cold (the controller's retry);
the feet released after an infeasible stance QP (the take-off); no solution (the hold
fallback)."""
SAME_QP_TODO = (
    "not done: the jumping phase's pitch-momentum-rate task and the flight's foot-from-CoM "
    "tasks have no counterpart among placo's dynamics tasks (they would need C++ tasks in "
    "placo); the rest needs corner point contacts under the 6-D stance equality, placo's own "
    "regularisations (torque 1e-3 by default) set to armswing's |qdd|^2, |F|^2 and |tau|^2, "
    "the armature in placo's model, and constant torque limits on the armswing side"
)


@dataclass(frozen=True)
class RecordedTick:
    """What the controller of one tick of a jump received, and what it gave."""

    phase: str
    q: np.ndarray
    v: np.ndarray
    references: References
    contacts: ContactSet
    release: bool
    torques_nm: np.ndarray


class _RecordingController:
    """Stands in for a phase's controller in :class:`_RecordingRun`: records every call."""

    def __init__(self, ticks: list[RecordedTick], phase: str, controller: PhaseController):
        self.ticks, self.phase, self.controller = ticks, phase, controller

    def compute(
        self,
        state: RobotState,
        references: References | None = None,
        contacts: ContactSet = (True, True),
        release_if_infeasible: bool = False,
    ) -> WbcSolution:
        q, v, refs = state.q.copy(), state.v.copy(), copy.deepcopy(references or References())
        solution = self.controller.compute(state, references, contacts, release_if_infeasible)
        self.ticks.append(
            RecordedTick(
                self.phase,
                q,
                v,
                refs,
                (bool(contacts[0]), bool(contacts[1])),
                release_if_infeasible,
                solution.torques_nm.copy(),
            )
        )
        return solution


class _RecordingRun(JumpRun):
    """A jump run that records, per tick, what its controller received."""

    def __init__(self, config: JumpConfig) -> None:
        super().__init__(config)
        self.ticks: list[RecordedTick] = []

    def controller_for(self, phase: str) -> PhaseController:
        recorder = _RecordingController(self.ticks, phase, super().controller_for(phase))
        return recorder  # type: ignore[return-value]  # only compute is called


def record_jump(scenario: str) -> tuple[JumpConfig, Robot, list[RecordedTick], dict]:
    """One closed-loop jump of ``scenario``; its config, robot, ticks and outcome summary."""
    config = JumpConfig(scenario=scenario)
    run = _RecordingRun(config)
    outcome = run.run()
    result = outcome.metadata["result"]
    summary = {k: result[k] for k in ("end", "took_off", "fell", "qp_fallbacks", "ticks")}
    return config, run.robot, run.ticks, summary


class _ForcedQp(WholeBodyQp):
    """The same QP with the shortcuts off: the solver is reset (no warm start, no kept basis,
    no active-set guess) before every tick, and daqp solves every tick, whatever the compiled
    tick's KKT checks found (they still run inside :func:`tick_qp`: there is no switch to
    skip them, so their cost is part of the forced tick)."""

    def solve_tick(self, state, tasks, contacts, cold=False):
        if type(contacts) is not tuple:
            contacts = tuple(contacts)
        solver = self.solver_for(contacts)
        solver.reset()
        table = self.task_table(tasks, contacts)
        if not (isinstance(solver, DaqpSolver) and solver.eliminate_equalities) or table.custom:
            return self.solve(self.build(state, tasks, contacts, in_place=True), True)
        state.fill_placements(table.frame_ids, table.placements)
        if table.python_tasks:
            rows_x, residual_x, sqrt_w_x, _ = self._fill_cost(
                self._workspace(contacts), state, table.python_tasks
            )
        else:
            rows_x, residual_x, sqrt_w_x = np.zeros((0, 0)), np.zeros(0), np.zeros(0)
        M, h = state.mass_matrix, state.nonlinear_effects
        nn, p, residual, same_basis, _ = tick_qp(  # type: ignore[call-arg]  # star-args
            M,
            h,
            state.com_position_in_world_m,
            state.q,
            state.v,
            table.placements,
            rows_x,
            residual_x,
            sqrt_w_x,
            solver.basis_valid,
            *state.kernel_views,
            *table.constants,
            solver.active_guess,
            solver.active_sides,
        )
        Hr, gr, rows, upper, lower, basic, nonbasic, W, t = table.reduced_views(nn, p)
        result = solver.solve_reduced(
            Hr, gr, rows, upper, lower, basic, nonbasic, W, t, residual, same_basis
        )
        if result.x is None:
            return result, None
        x, tau = expand_with_torques(result.x, basic, nonbasic, W, t, M, h, table.corner_jacobian)
        result.x = x
        nv = self.robot.nv
        return result, WbcSolution(
            qdd=x[:nv],
            forces_in_world_n=x[nv:].reshape(-1, 3),
            torques_nm=tau,
            contacts=contacts,
            status="optimal",
            solver_status=result.status,
            iterations=result.iterations,
        )


def _controllers(robot: Robot, config: JumpConfig, forced: bool) -> dict[str, PhaseController]:
    """Fresh controllers of a jump's phases, as :class:`JumpRun` makes them (the crouch is
    the standing controller's); ``forced``: with the shortcuts off (:class:`_ForcedQp`)."""
    controllers = {
        phase: PhaseController(robot, config.phase_wbc(phase), arm_swing=config.arm_swing)
        for phase in CONTROLLER_PHASES
    }
    if forced:
        for controller in controllers.values():
            controller.qp.__class__ = _ForcedQp
    controllers["crouch"] = controllers["stand"]
    return controllers


def _solved_by(solution: WbcSolution) -> str:
    """The path of :data:`SOLVE_PATHS` that gave this tick's torques."""
    if solution.status == RELEASED:
        return "released"
    if solution.status == "fallback_cold_start":
        return "daqp_cold_retry"
    if solution.status not in SOLVED_STATUSES:
        return "failed"
    if solution.solver_status == UNCONSTRAINED:
        return "unconstrained"
    if solution.solver_status == ACTIVE_SET_HELD:
        return "active_set_held"
    return "daqp"


def _replay(
    robot: Robot, config: JumpConfig, ticks: list[RecordedTick], forced: bool
) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Every tick through fresh controllers; per tick the time [ns] of the state update plus
    ``compute``, the path that solved it and the torques."""
    controllers = _controllers(robot, config, forced)
    state = RobotState(robot)
    times = np.empty(len(ticks), dtype=np.int64)
    paths: list[str] = []
    torques = np.empty((len(ticks), robot.nu))
    clock = time.perf_counter_ns
    for i, tick in enumerate(ticks):
        controller = controllers[tick.phase]
        t0 = clock()
        state.update(tick.q, tick.v)
        solution = controller.compute(state, tick.references, tick.contacts, tick.release)
        times[i] = clock() - t0
        paths.append(_solved_by(solution))
        torques[i] = solution.torques_nm
    return times, paths, torques


def _floor(robot: Robot, ticks: list[RecordedTick]) -> np.ndarray:
    """Per tick the time [ns] of ``computeAllTerms`` + ``updateFramePlacements`` alone."""
    model, data = robot.model, robot.model.createData()
    times = np.empty(len(ticks), dtype=np.int64)
    clock = time.perf_counter_ns
    for i, tick in enumerate(ticks):
        t0 = clock()
        pin.computeAllTerms(model, data, tick.q, tick.v)
        pin.updateFramePlacements(model, data)
        times[i] = clock() - t0
    return times


def _stats(times_ns: np.ndarray) -> dict[str, float]:
    t = times_ns / 1e3
    return {
        "median_us": float(np.median(t)),
        "p99_us": float(np.percentile(t, 99)),
        "max_us": float(np.max(t)),
    }


def _figures(
    prefix: str, times_ns: np.ndarray, phases: np.ndarray, scenarios: np.ndarray
) -> dict[str, float]:
    """``<prefix>_tick_*``, ``<prefix>_<phase>_*`` and ``<prefix>_<scenario>_tick_*``."""
    out = {f"{prefix}_tick_{k}": v for k, v in _stats(times_ns).items()}
    for phase in REPLAY_PHASES:
        for k, v in _stats(times_ns[phases == phase]).items():
            out[f"{prefix}_{phase}_{k}"] = v
    for scenario in REPLAY_SCENARIOS:
        for k, v in _stats(times_ns[scenarios == scenario]).items():
            out[f"{prefix}_{scenario.lower()}_tick_{k}"] = v
    return out


def replay_figures(rounds: int) -> dict:
    """Replay, forced replay and floor of a recorded AS and NAS jump (see the module doc)."""
    jumps = [record_jump(s) for s in REPLAY_SCENARIOS]
    out: dict = {
        "replay_jumps": {
            s: {**summary, "controller_ticks": len(ticks)}
            for s, (_, _, ticks, summary) in zip(REPLAY_SCENARIOS, jumps, strict=True)
        }
    }
    phases = np.array([t.phase for _, _, ticks, _ in jumps for t in ticks])
    scenarios = np.array(
        [s for s, (_, _, ticks, _) in zip(REPLAY_SCENARIOS, jumps, strict=True) for _ in ticks]
    )
    recorded_tau = np.array([t.torques_nm for _, _, ticks, _ in jumps for t in ticks])
    per_round: dict[str, list[dict[str, float]]] = {"replay": [], "forced": []}
    floors: list[dict[str, float]] = []
    best: dict[str, np.ndarray] = {}  # per tick, its shortest time over the rounds [ns]
    paths: dict[str, list[str]] = {}
    worst: dict[str, dict] = {}
    taus: dict[str, np.ndarray] = {}
    first_tick = {s: int(np.flatnonzero(scenarios == s)[0]) for s in REPLAY_SCENARIOS}

    def where(times_ns: np.ndarray, i: int, tick_paths: list[str]) -> dict:
        """Tick ``i``: its time, jump, phase, tick number in its jump and solve path."""
        return {
            "us": float(times_ns[i] / 1e3),
            "scenario": str(scenarios[i]),
            "phase": str(phases[i]),
            "tick": i - first_tick[str(scenarios[i])],
            "solved_by": tick_paths[i],
        }

    # Alternate replay, forced replay and floor in rounds (the host's speed drifts); each
    # figure is the median over the rounds of that round's figure.
    for _ in range(rounds):
        for kind in ("replay", "forced"):
            times, kind_paths, kind_tau = [], [], []
            for config, robot, ticks, _ in jumps:
                t, p, tau = _replay(robot, config, ticks, forced=kind == "forced")
                times.append(t)
                kind_paths += p
                kind_tau.append(tau)
            all_times = np.concatenate(times)
            per_round[kind].append(_figures(kind, all_times, phases, scenarios))
            best[kind] = np.minimum(best[kind], all_times) if kind in best else all_times
            if kind in paths and paths[kind] != kind_paths:
                raise RuntimeError(f"{kind}: the solve paths differ between rounds")
            paths[kind], taus[kind] = kind_paths, np.concatenate(kind_tau)
            i = int(np.argmax(all_times))
            if all_times[i] / 1e3 > worst.get(kind, {}).get("us", -1.0):
                worst[kind] = where(all_times, i, kind_paths)
        floors.append(_stats(np.concatenate([_floor(r, ticks) for _, r, ticks, _ in jumps])))
    for kind in ("replay", "forced"):
        for key in per_round[kind][0]:
            out[key] = float(np.median([r[key] for r in per_round[kind]]))
        out[f"{kind}_tick_max_us_any_round"] = worst[kind]["us"]
        out[f"{kind}_tick_max_at"] = worst[kind]
        out[f"{kind}_solved_by"] = {p: paths[kind].count(p) for p in SOLVE_PATHS}
        for scenario in REPLAY_SCENARIOS:
            mine = [p for p, s in zip(paths[kind], scenarios, strict=True) if s == scenario]
            out[f"{kind}_{scenario.lower()}_solved_by"] = {p: mine.count(p) for p in SOLVE_PATHS}
    out["replay_solved_by_phase"] = {
        phase: {
            p: n
            for p in SOLVE_PATHS
            if (
                n := sum(
                    a == p and b == phase for a, b in zip(paths["replay"], phases, strict=True)
                )
            )
        }
        for phase in REPLAY_PHASES
    }
    out["replay_max_tau_diff_vs_run_nm"] = float(np.max(np.abs(taus["replay"] - recorded_tau)))
    # Where both replays solved this tick's QP with its contacts (not released, no hold).
    both = np.array(
        [
            a not in ("failed", "released") and b not in ("failed", "released")
            for a, b in zip(paths["replay"], paths["forced"], strict=True)
        ]
    )
    out["forced_max_tau_diff_vs_replay_nm"] = float(
        np.max(np.abs(taus["forced"][both] - taus["replay"][both]))
    )
    for kind in ("replay", "forced"):
        for k, v in _stats(best[kind]).items():
            out[f"{kind}_tick_{k}_best_of_rounds"] = v
        out[f"{kind}_tick_max_best_of_rounds_at"] = where(
            best[kind], int(np.argmax(best[kind])), paths[kind]
        )
    out["floor_us"] = float(np.median([f["median_us"] for f in floors]))
    out["floor_us_per_round"] = [round(f["median_us"], 2) for f in floors]
    out["floor_p99_us"] = float(np.median([f["p99_us"] for f in floors]))
    out["floor_max_us"] = float(np.median([f["max_us"] for f in floors]))
    out["replay_tick_median_over_floor"] = out["replay_tick_median_us"] / out["floor_us"]
    out["forced_tick_median_over_floor"] = out["forced_tick_median_us"] / out["floor_us"]
    out["same_qp_max_tau_diff_nm"] = None
    out["replay_ratio_median"] = None
    out["same_qp_note"] = SAME_QP_TODO
    out["goals"] = {
        "replay_ratio_median<=1": None,
        "replay_tick_max_us<1000": out["replay_tick_max_us"] < 1000.0,
        "replay_tick_median_us<=4*floor_us": out["replay_tick_median_over_floor"] <= 4.0,
    }
    return out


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
        "--replay-only",
        action="store_true",
        help="only the replay of an AS and a NAS jump, its forced form and the floor (no placo)",
    )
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
    if args.replay_only:
        result.update(replay_figures(args.rounds))
        _print(result, args.json)
        return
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
    result.update(replay_figures(args.rounds))
    _print(result, args.json)


def _print(result: dict, as_json: bool) -> None:
    if not as_json:
        for key, value in result.items():
            print(f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
