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
  every tick whatever the KKT checks found (they still run, inside ``tick_core``, and are
  part of the forced time). ``forced_max_tau_diff_vs_replay_nm``: the same QP's solution.
- parts: one more replay with ``WholeBodyQp.part_times_ns`` on, the median time of each
  part of a tick (``replay_parts_median_us``, and per phase; the parts: :data:`PARTS`).
- floor: ``pin.computeAllTerms`` + ``pin.updateFramePlacements`` alone at every replayed
  state, with the same timer (``floor_us``, the median; ``replay_tick_median_over_floor``).
- bound: per replayed tick, only the calls that this design cannot do without, back to
  back: Pinocchio's (``computeAllTerms``, ``updateFramePlacements``, each filled frame's
  Jacobian and drift, one ``log3`` per weighted orientation task) and the two compiled
  ones (the tasks' kernels, ``tick_core``), with none of armswing's Python around them
  (``bound_us``, the median; ``bound_over_floor``, per round then the median). A lower
  bound of the tick: what a tick would cost if all of its Python bookkeeping were free.

Each replay figure is the median over ``--rounds`` alternating rounds of replay, forced
replay, floor and bound; ``*_tick_max_us_any_round`` and ``*_tick_max_at`` give the worst tick of
all rounds and where it was. On a shared host a tick's time includes whatever preempted
it: ``*_best_of_rounds`` give the median, p99 and max over the ticks of each tick's
shortest time over the rounds (the tick's own cost, with one-off preemptions taken out as
far as the rounds allow), and ``floor_p99_us`` / ``floor_max_us`` show the host's noise on a
computation that never varies in its work.

placo on the same QP (not with ``--replay-only``): the replay again, through controllers with
the comparison's constraints (the peak torques as constant limits at any speed, no joint
limits; the rest as in the run), and placo's DynamicsSolver on the same ticks with the same
QP: four unilateral point contacts per sole at armswing's corners (fixed links added to a copy
of the URDF) under the sole's 6-D stance equality (a hard frame task), the same friction
pyramid (armswing's ``+-f_x +-f_y <= mu f_z`` is placo's square pyramid turned by 45 degrees
with ``mu / sqrt 2``), the same tasks, gains, weights and references, the arms' hold law as a
hard joints task (NAS), the armature in placo's mass matrix, and the same regularisations of
qdd, F and tau. The jumping phase is left out (``same_qp_excluded``: placo has no task on the
centroidal momentum); the flight's sole-from-CoM tasks are placo position tasks whose targets
carry the CoM's state and gravity (the same cost there: in flight the CoM accelerates at g
whatever qdd). ``same_qp_max_tau_diff_nm`` / ``same_qp_max_qdd_diff``: the largest
difference of the two solutions over the ticks both solved; ``replay_ratio_median``: the
median armswing tick over the median placo tick (placo's tick: the state set,
``update_kinematics``, the references written into its tasks and ``solve``;
``same_qp_placo_solve_median_us``: ``solve`` alone), the median over the rounds.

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
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import ActuatorLimits, Robot, load_robot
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
from armswing.wbc.qp import WholeBodyQp
from armswing.wbc.solvers import ACTIVE_SET_HELD, SOLVERS, UNCONSTRAINED
from armswing.wbc.solvers.reduced_qp import tick_core
from armswing.wbc.tasks import ComTask, FootTask, OrientationTask, PostureTask
from armswing.wbc.tasks.base import WEIGHT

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
    try:
        python = _placo_python(venv)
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
            error = _run_placo_side(
                [str(python), str(script), str(robot.config.model_path), str(states), str(out_path)]
            )
            if error is not None:
                return {"error": error}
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
        self.tick_phase = "stand"

    def _references(self, spec: Any, t_s: float) -> Any:
        # The phase's log label names the tick (crouch and settle: crouch, the rest:
        # landing), as the log does; its controller is that phase's.
        self.tick_phase = str(spec.log_label)
        return super()._references(spec, t_s)

    def controller_for(self, phase: str) -> PhaseController:
        controller = super().controller_for(phase)
        recorder = _RecordingController(self.ticks, self.tick_phase, controller)
        return recorder  # type: ignore[return-value]  # only compute is called


def record_jump(scenario: str) -> tuple[JumpConfig, Robot, list[RecordedTick], dict]:
    """One closed-loop jump of ``scenario``; its config, robot, ticks and outcome summary."""
    config = JumpConfig(scenario=scenario)
    run = _RecordingRun(config)
    outcome = run.run()
    result = outcome.metadata["result"]
    summary = {k: result[k] for k in ("end", "took_off", "fell", "qp_fallbacks", "ticks")}
    return config, run.robot, run.ticks, summary


def _run_placo_side(command: list[str]) -> str | None:
    """Run the placo side (a subprocess in placo's venv); the error line, or None."""
    run = subprocess.run(command, capture_output=True, text=True, timeout=600)
    if run.returncode == 0:
        return None
    tail = (run.stderr or run.stdout).strip().splitlines()[-3:]
    return f"placo side exited {run.returncode}: {' | '.join(tail)}"


class _ForcedQp(WholeBodyQp):
    """The same QP with the shortcuts off: the solver is reset (no warm start, no kept basis,
    no active-set guess) before every tick, and daqp solves every tick, whatever the compiled
    tick's KKT checks found (they still run inside the compiled tick, so their cost is part
    of the forced tick)."""

    kernel_shortcuts = False

    def solve_tick(self, state, tasks, contacts, cold=False):
        return super().solve_tick(state, tasks, contacts, cold=True)


def _controllers(
    robot: Robot, config: JumpConfig, forced: bool, same_qp: bool = False
) -> dict[str, PhaseController]:
    """Fresh controllers of a jump's phases, as :class:`JumpRun` makes them (the crouch is
    the standing controller's); ``forced``: with the shortcuts off (:class:`_ForcedQp`);
    ``same_qp``: with the constraints of the placo comparison (constant torque limits, the
    peak torques at any speed; no joint limits)."""
    actuators = None
    if same_qp:
        limits = robot.limits
        constant = ActuatorLimits(
            limits.torque_nm, np.full(robot.nu, 1e9), limits.torque_speed_knee
        )
        actuators = ActuatorModel(constant)
    controllers = {
        phase: PhaseController(
            robot, config.phase_wbc(phase), arm_swing=config.arm_swing, actuators=actuators
        )
        for phase in CONTROLLER_PHASES
    }
    for controller in controllers.values():
        if forced:
            controller.qp.__class__ = _ForcedQp
        if same_qp:  # held by the compiled tick's tables: built again after the change
            joint_limits = controller.qp.joint_limits
            joint_limits.lower_rad = np.full(robot.nu, -1e9)
            joint_limits.upper_rad = np.full(robot.nu, 1e9)
            joint_limits.config = replace(joint_limits.config, max_acceleration_rad_s2=1e9)
            controller.qp.clear_tables()
            controller.build_tables()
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


PARTS = ("update", "prepare", "frames", "task_kernels", "reduced_qp", "solve", "solution", "other")
"""The parts of a replayed tick (``replay_parts_median_us``): the state update (Pinocchio's
``computeAllTerms`` and ``updateFramePlacements``, the state's checks and its copies of q
and v), the tasks' ``prepare`` (Pinocchio's ``log3``), the frames' Jacobians, drifts and
placements (Pinocchio's), the tasks' composed kernels, the reduced QP and its KKT checks
(``tick_core``; when a shortcut holds, the solution's x and torques in the same call), the
solve (a shortcut's record, or daqp and the expansion with the torques), the solution
object, and the rest of ``compute`` (references, bookkeeping)."""


def _parts(robot: Robot, config: JumpConfig, ticks: list[RecordedTick]) -> dict[str, np.ndarray]:
    """One more replay, with ``WholeBodyQp.part_times_ns`` on: per tick the time [ns] of each
    of :data:`PARTS` (ticks that solved more than once, a cold retry or a release, are
    left out)."""
    controllers = _controllers(robot, config, forced=False)
    for controller in controllers.values():
        controller.qp.part_times_ns = []
    state = RobotState(robot)
    clock = time.perf_counter_ns
    rows: dict[str, list[list[float]]] = {}
    for tick in ticks:
        controller = controllers[tick.phase]
        stamps = controller.qp.part_times_ns
        assert stamps is not None
        before = len(stamps)
        t0 = clock()
        state.update(tick.q, tick.v)
        t1 = clock()
        controller.compute(state, tick.references, tick.contacts, tick.release)
        t2 = clock()
        if len(stamps) != before + 1:
            continue
        s = np.diff(np.array(stamps[-1], dtype=np.int64))
        rows.setdefault(tick.phase, []).append([t1 - t0, *s, (t2 - t1) - s.sum()])
    return {phase: np.array(r) for phase, r in rows.items()}


def parts_figures(jumps: list) -> dict:
    """``replay_parts_median_us``: the median of each part over the ticks of both jumps, and
    per phase (``replay_parts_<phase>_median_us``)."""
    per_phase: dict[str, list[np.ndarray]] = {}
    for config, robot, ticks, _ in jumps:
        for phase, rows in _parts(robot, config, ticks).items():
            per_phase.setdefault(phase, []).append(rows)
    every = np.concatenate([r for rows in per_phase.values() for r in rows])

    def medians(rows: np.ndarray) -> dict[str, float]:
        return {name: round(float(np.median(rows[:, i])) / 1e3, 3) for i, name in enumerate(PARTS)}

    out: dict = {"replay_parts_median_us": medians(every)}
    for phase, rows in per_phase.items():
        out[f"replay_parts_{phase}_median_us"] = medians(np.concatenate(rows))
    return out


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


def _bound(robot: Robot, config: JumpConfig, ticks: list[RecordedTick]) -> np.ndarray:
    """Per tick the time [ns] of the tick's work that no Python bookkeeping of armswing's
    adds: Pinocchio's calls (``computeAllTerms``, ``updateFramePlacements``, each filled
    frame's ``getFrameJacobian`` and ``getFrameClassicalAcceleration``, one ``log3`` per
    weighted orientation task) and the two compiled calls (the tasks' kernels and
    ``tick_core``), back to back with nothing kept. Each tick is first computed as in the
    replay (untimed), so that the calls see that tick's tables, references and warm start.
    Left out: the copies into the tables, the references, the solution object, and daqp on
    the ticks it solves; so the figure is a lower bound of a tick of this design."""
    controllers = _controllers(robot, config, forced=False)
    state = RobotState(robot)
    model, data = robot.model, state.data
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    rotation = np.eye(3)
    times = np.empty(len(ticks), dtype=np.int64)
    clock = time.perf_counter_ns
    for i, tick in enumerate(ticks):
        controller = controllers[tick.phase]
        state.update(tick.q, tick.v)
        solution = controller.compute(state, tick.references, tick.contacts, tick.release)
        qp, cfg = controller.qp, controller.qp.config
        table = qp.task_table(controller.tasks, solution.contacts)
        solver = qp.solver_for(solution.contacts)
        frames = [table.frame_ids[slot] for slot in table.frame_slots()]
        n_log3 = sum(1 for task in table.prepared if task.parameters[WEIGHT] != 0.0)
        q, v, M, h = state.q, state.v, state.mass_matrix, state.nonlinear_effects
        com, Ag = state.com_position_in_world_m, state.centroidal_momentum_matrix
        dAg = state.centroidal_momentum_matrix_derivative
        kernels, task_struct = table.evaluate_tasks, table.task_struct
        tick_struct = table.tick_struct
        x_out, tau_out = np.empty(table.n_variables), np.empty(robot.nu)
        acc_reg, force_reg = cfg.acceleration_regularisation, cfg.force_regularisation
        basis_valid, guess, sides = solver.basis_valid, solver.active_guess, solver.active_sides
        t0 = clock()
        pin.computeAllTerms(model, data, q, v)
        pin.updateFramePlacements(model, data)
        for fid in frames:
            pin.getFrameJacobian(model, data, fid, lwa)
            pin.getFrameClassicalAcceleration(model, data, fid, lwa)
        for _ in range(n_log3):
            pin.log3(rotation)
        k = kernels(q, v, com, Ag, dAg, task_struct, acc_reg, force_reg)
        tick_core(M, h, q, v, k, basis_valid, tick_struct, guess, sides, x_out, tau_out)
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


def replay_figures(rounds: int, placo_venv: Path | None) -> dict:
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
    bounds: list[dict[str, float]] = []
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
        bounds.append(_stats(np.concatenate([_bound(r, c, ticks) for c, r, ticks, _ in jumps])))
    out.update(parts_figures(jumps))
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
    out["bound_us"] = float(np.median([b["median_us"] for b in bounds]))
    out["bound_us_per_round"] = [round(b["median_us"], 2) for b in bounds]
    out["bound_over_floor"] = float(
        np.median([b["median_us"] / f["median_us"] for b, f in zip(bounds, floors, strict=True)])
    )
    out["forced_tick_median_over_floor"] = out["forced_tick_median_us"] / out["floor_us"]
    if placo_venv is None:
        out["same_qp_error"] = "skipped (--replay-only)"
    else:
        try:
            out.update(same_qp_figures(jumps, placo_venv, rounds))
        except Exception as e:  # placo's side is optional: report, do not fail the rest
            out["same_qp_error"] = f"{type(e).__name__}: {e}"
    out.setdefault("same_qp_max_tau_diff_nm", None)
    out.setdefault("replay_ratio_median", None)
    ratio = out.get("replay_ratio_median")
    out["goals"] = {
        "replay_ratio_median<=1": None if ratio is None else ratio <= 1.0,
        "replay_tick_max_us<1000": out["replay_tick_max_us"] < 1000.0,
        "replay_tick_median_us<=4*floor_us": out["replay_tick_median_over_floor"] <= 4.0,
    }
    return out


# ----------------------------------------------------------------------- same QP
SAME_QP_UNSUPPORTED = (
    "jumping: its pitch-momentum-rate task (eqs. 20-21) has no counterpart among placo's "
    "dynamics tasks (a task on the centroidal momentum needs a C++ task in placo)"
)

PLACO_SAME_QP = r"""
import json, sys, time
import numpy as np
import placo
meta_path, out_path = sys.argv[1:3]
meta = json.load(open(meta_path))
# Corner frames on the soles (fixed links: no degree of freedom is added).
urdf, extra, corner_frames = open(meta["urdf"]).read(), "", []
for foot in meta["foot_frames"]:
    names = [f"{foot}_corner_{i}" for i in range(len(meta["corners"]))]
    for name, c in zip(names, meta["corners"]):
        extra += (f'<link name="{name}"/><joint name="{name}_fixed" type="fixed">'
                  f'<parent link="{foot}"/><child link="{name}"/>'
                  f'<origin xyz="{c[0]!r} {c[1]!r} {c[2]!r}" rpy="0 0 0"/></joint>')
    corner_frames.append(names)
open(out_path + ".urdf", "w").write(urdf.replace("</robot>", extra + "</robot>"))
robot = placo.RobotWrapper(out_path + ".urdf", placo.Flags.ignore_collisions)
joints = meta["joint_names"]
for name, armature, peak in zip(joints, meta["armature"], meta["peak_torque"]):
    robot.set_rotor_inertia(name, armature)  # M + armature, as armswing's
    robot.set_gear_ratio(name, 1.0)
    robot.set_torque_limit(name, peak)
# armswing's pyramid +-fx +-fy <= mu fz is placo's |fx'|, |fy'| <= (mu / sqrt 2) fz in axes
# turned by 45 degrees about z.
c45 = np.sqrt(0.5)
R45 = np.array([[c45, -c45, 0.0], [c45, c45, 0.0], [0.0, 0.0, 1.0]])
GRAVITY = np.array([0.0, 0.0, -9.81])

def make(spec, held):
    s = placo.DynamicsSolver(robot)
    s.mask_fbase(False)
    s.enable_torque_limits(True)
    s.torque_cost = meta["reg_tau"]
    # placo's regularisation weighs every variable (qdd and forces) alike.
    s.problem.regularization = meta["reg_qdd"]
    feet = []
    for foot, names in zip(meta["foot_frames"], corner_frames):
        stance = s.add_frame_task(foot, np.eye(4))  # hard when in contact: J qdd + Jdot v = 0
        stance.configure(foot, "hard", 1.0, 1.0)
        position, orientation = stance.position(), stance.orientation()
        position.kp = position.kd = orientation.kp = orientation.kd = 0.0
        points = []
        for name in names:
            corner = s.add_position_task(name, np.zeros(3))  # its Jacobian only (weight 0)
            corner.configure(name, "soft", 0.0)
            corner.kp = corner.kd = 0.0
            contact = s.add_unilateral_point_contact(corner)
            contact.mu = meta["mu"] * c45
            contact.R_world_surface = R45
            contact.weight_forces = meta["reg_f"] - meta["reg_qdd"]
            points.append(contact)
        feet.append((stance, points))
    if held:  # NAS: the arms' hold law, an equality
        hold = s.add_joints_task()
        hold.set_joints({n: q for n, q in zip(joints, meta["hold_rad"]) if n in held})
        hold.configure("hold", "hard", 1.0)
        hold.kp, hold.kd = meta["hold_kp"], meta["hold_kd"]
    tasks = []
    for i, t in enumerate(spec):
        kind = t["kind"]
        if kind == "com":
            task = s.add_com_task(np.zeros(3))
        elif kind == "orientation":
            task = s.add_orientation_task(t["frame"], np.eye(3))
        elif kind == "joints":
            task = s.add_joints_task()
        else:  # a sole from the CoM, in flight (see below)
            task = s.add_position_task(t["frame"], np.zeros(3))
        task.configure(f"{kind}_{i}", "soft", t["weight"])
        task.kp, task.kd = t["kp"], t["kd"]
        tasks.append((kind, task))
    return s, feet, tasks

out = {}
for scenario, sc in meta["scenarios"].items():
    data = np.load(sc["data"])
    solvers = {phase: make(spec, sc["held"]) for phase, spec in sc["specs"].items()}
    Q, V, P, CT, PAR = data["q"], data["v"], data["phase"], data["contacts"], data["params"]
    n, nu = len(Q), len(joints)
    tau = np.full((n, nu), np.nan)
    qdd = np.full((n, V.shape[1]), np.nan)
    ok = np.zeros(n, dtype=bool)
    times, solve_times = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    clock = time.perf_counter_ns
    for i in range(n):
        s, feet, tasks = solvers[str(P[i])]
        t0 = clock()
        robot.state.q = Q[i]
        robot.state.qd = V[i]
        robot.update_kinematics()
        for (stance, points), on in zip(feet, CT[i]):
            stance.configure("stance", "hard" if on else "soft", 1.0 if on else 0.0, 1.0 if on else 0.0)
            for contact in points:
                contact.active = bool(on)
        for (kind, task), p in zip(tasks, PAR[i]):
            if kind == "com":
                task.target_world, task.dtarget_world, task.ddtarget_world = p[3:6], p[6:9], p[9:12]
            elif kind == "orientation":
                task.R_world_frame = p[3:12].reshape(3, 3)
                task.omega_world, task.domega_world = p[12:15], p[15:18]
            elif kind == "joints":
                task.set_joints(dict(zip(joints, p[3:3 + nu])))
            else:
                # armswing's sole-from-CoM task in flight, where the CoM's acceleration is
                # gravity whatever qdd (the free-floating rows of the dynamics): the same cost
                # as a world position task whose targets carry the CoM's state and gravity.
                c, vc = robot.com_world(), robot.com_jacobian() @ V[i]
                task.target_world, task.dtarget_world = p[3:6] + c, p[6:9] + vc
                task.ddtarget_world = p[9:12] + GRAVITY
        t1 = clock()
        result = s.solve(False)
        t2 = clock()
        times[i], solve_times[i] = t2 - t0, t2 - t1
        ok[i] = result.success
        if result.success:
            tau[i], qdd[i] = np.asarray(result.tau)[6:], result.qdd
    np.savez(out_path + "." + scenario + ".npz", tau=tau, qdd=qdd, ok=ok, times=times,
             solve_times=solve_times)
    out[scenario] = out_path + "." + scenario + ".npz"
json.dump(out, open(out_path, "w"))
"""


def _placo_python(venv: Path) -> Path:
    """The placo venv's Python, created with ``pip install placo`` if missing (may raise)."""
    python = venv / "bin" / "python"
    if not python.exists():
        subprocess.run(
            [sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True, text=True
        )
        subprocess.run(
            [str(python), "-m", "pip", "install", "-q", "placo"],
            check=True,
            capture_output=True,
            text=True,
        )
    return python


def _same_qp_spec(robot: Robot, controller: PhaseController) -> list[dict] | None:
    """The controller's tasks as placo will state them, or None if placo cannot."""
    spec = []
    for task in controller.tasks:
        if isinstance(task, ComTask):
            kind, frame = "com", None
        elif isinstance(task, FootTask) and task.relative_to_com:
            kind, frame = "sole_from_com", robot.model.frames[task.frame_id].name
        elif isinstance(task, OrientationTask):
            kind, frame = "orientation", robot.model.frames[task.frame_id].name
        elif isinstance(task, PostureTask):
            kind, frame = "joints", None
        else:  # the pitch momentum task (or a world foot task, not used by the jump)
            return None
        gains = task.gains
        spec.append(
            {"kind": kind, "frame": frame, "weight": gains.weight, "kp": gains.kp, "kd": gains.kd}
        )
    return spec


@dataclass
class _SameQpSide:
    """armswing's side of the same-QP comparison for one jump."""

    phases: np.ndarray  # per tick: the phase (the crouch's controller is "stand")
    compared: np.ndarray  # per tick: placo states the same QP (and armswing solved it)
    contacts: np.ndarray
    params: np.ndarray
    tau: np.ndarray
    qdd: np.ndarray
    times: np.ndarray  # [ns]


def _same_qp_replay(robot: Robot, config: JumpConfig, ticks: list[RecordedTick]) -> _SameQpSide:
    """The replay through controllers with the comparison's constraints (constant torque
    limits, no joint limits), timed as :func:`_replay`; records each tick's QP data."""
    controllers = _controllers(robot, config, forced=False, same_qp=True)
    specs = {p: _same_qp_spec(robot, c) for p, c in controllers.items()}
    state = RobotState(robot)
    n = len(ticks)
    tasks = [t for c in controllers.values() for t in c.tasks]
    n_tasks = max(len(c.tasks) for c in controllers.values())
    width = max(t.parameters.shape[0] for t in tasks)
    side = _SameQpSide(
        phases=np.array([t.phase for t in ticks]),
        compared=np.zeros(n, dtype=bool),
        contacts=np.zeros((n, 2), dtype=bool),
        params=np.zeros((n, n_tasks, width)),
        tau=np.zeros((n, robot.nu)),
        qdd=np.zeros((n, robot.nv)),
        times=np.empty(n, dtype=np.int64),
    )
    clock = time.perf_counter_ns
    for i, tick in enumerate(ticks):
        controller = controllers[tick.phase]
        t0 = clock()
        state.update(tick.q, tick.v)
        solution = controller.compute(state, tick.references, tick.contacts, tick.release)
        side.times[i] = clock() - t0
        side.compared[i] = specs[tick.phase] is not None and solution.status in (
            "optimal",
            "fallback_cold_start",
        )
        side.contacts[i] = solution.contacts
        side.tau[i], side.qdd[i] = solution.torques_nm, solution.qdd
        for k, task in enumerate(controller.tasks):
            side.params[i, k, : task.parameters.shape[0]] = task.parameters
    return side


def same_qp_figures(jumps: list, venv: Path, rounds: int) -> dict:
    """placo's DynamicsSolver on the replay's QPs (see the module doc)."""
    try:
        python = _placo_python(venv)
    except subprocess.CalledProcessError as e:
        return {"same_qp_error": f"placo install failed: {(e.stderr or '').strip()[-300:]}"}
    robot = jumps[0][1]
    limits = robot.limits
    out: dict = {}
    per_round: list[dict[str, float]] = []
    with tempfile.TemporaryDirectory() as tmp:
        meta: dict = {
            "urdf": str(robot.config.model_path),
            "joint_names": list(robot.joint_names),
            "foot_frames": list(robot.config.foot_frames),
            "corners": robot.config.corners_in_foot_m.tolist(),
            "armature": [float(a) for a in robot.model.armature[6:]],
            "peak_torque": [float(t) for t in limits.torque_nm],
            "scenarios": {},
        }
        sides: dict[str, _SameQpSide] = {}
        for r in range(rounds):
            for scenario, (config, jump_robot, ticks, _) in zip(
                REPLAY_SCENARIOS, jumps, strict=True
            ):
                side = sides[scenario] = _same_qp_replay(jump_robot, config, ticks)
                if r:
                    continue
                controllers = _controllers(jump_robot, config, forced=False, same_qp=True)
                qp, cfg = controllers["stand"].qp, controllers["stand"].config
                meta.update(
                    mu=qp.friction.mu,
                    reg_qdd=cfg.acceleration_regularisation,
                    reg_f=cfg.force_regularisation,
                    reg_tau=cfg.torque_regularisation,
                    hold_rad=[float(q) for q in qp.joint_hold.reference_rad],
                    hold_kp=qp.joint_hold.config.kp_1_s2,
                    hold_kd=qp.joint_hold.config.kd_1_s,
                )
                data = Path(tmp) / f"{scenario}.npz"
                c = side.compared
                np.savez(
                    data,
                    q=np.array([t.q for t in ticks])[c],
                    v=np.array([t.v for t in ticks])[c],
                    phase=np.where(side.phases == "crouch", "stand", side.phases)[c],
                    contacts=side.contacts[c],
                    params=side.params[c],
                )
                held = qp.joint_hold.held_mask
                meta["scenarios"][scenario] = {
                    "data": str(data),
                    "held": [n for n, h in zip(robot.joint_names, held, strict=True) if h],
                    "specs": {
                        p: s
                        for p, ctrl in controllers.items()
                        if p != "crouch" and (s := _same_qp_spec(jump_robot, ctrl)) is not None
                    },
                }
            (Path(tmp) / "meta.json").write_text(json.dumps(meta))
            out_path = Path(tmp) / "out.json"
            error = _run_placo_side(
                [str(python), "-c", PLACO_SAME_QP, str(Path(tmp) / "meta.json"), str(out_path)]
            )
            if error is not None:
                return {"same_qp_error": error}
            files = json.loads(out_path.read_text())
            placo = {s: dict(np.load(files[s])) for s in REPLAY_SCENARIOS}
            per_round.append(_same_qp_round(sides, placo, out if not r else None))
    for key in per_round[0]:
        out[key] = float(np.median([p[key] for p in per_round]))
    out["replay_ratio_median_per_round"] = [round(p["replay_ratio_median"], 3) for p in per_round]
    return out


def _same_qp_round(sides: dict[str, _SameQpSide], placo: dict, checks: dict | None) -> dict:
    """One round's timings (and, into ``checks``, the agreement of the two solutions)."""
    ours = np.concatenate([s.times[s.compared] for s in sides.values()])
    phases = np.concatenate([s.phases[s.compared] for s in sides.values()])
    theirs = np.concatenate([placo[k]["times"] for k in sides])
    solve = np.concatenate([placo[k]["solve_times"] for k in sides])
    ok = np.concatenate([placo[k]["ok"] for k in sides])
    if checks is not None:
        tau = np.concatenate([s.tau[s.compared] for s in sides.values()])
        qdd = np.concatenate([s.qdd[s.compared] for s in sides.values()])
        placo_tau = np.concatenate([placo[k]["tau"] for k in sides])
        placo_qdd = np.concatenate([placo[k]["qdd"] for k in sides])
        checks["same_qp_phases"] = ["stand", "crouch", "flight", "landing"]
        checks["same_qp_excluded"] = SAME_QP_UNSUPPORTED
        checks["same_qp_ticks"] = len(ok)
        checks["same_qp_placo_failed"] = int((~ok).sum())
        checks["same_qp_max_tau_diff_nm"] = float(np.max(np.abs(placo_tau[ok] - tau[ok])))
        checks["same_qp_max_qdd_diff"] = float(np.max(np.abs(placo_qdd[ok] - qdd[ok])))
    ours, theirs, solve, phases = ours[ok], theirs[ok], solve[ok], phases[ok]
    result = {
        "same_qp_armswing_tick_median_us": float(np.median(ours) / 1e3),
        "same_qp_placo_tick_median_us": float(np.median(theirs) / 1e3),
        "same_qp_placo_tick_p99_us": float(np.percentile(theirs, 99) / 1e3),
        "same_qp_placo_tick_max_us": float(np.max(theirs) / 1e3),
        "same_qp_placo_solve_median_us": float(np.median(solve) / 1e3),
        "replay_ratio_median": float(np.median(ours) / np.median(theirs)),
    }
    for phase in ("stand", "crouch", "flight", "landing"):
        m = phases == phase
        result[f"replay_ratio_{phase}_median"] = float(np.median(ours[m]) / np.median(theirs[m]))
    return result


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
        result.update(replay_figures(args.rounds, None))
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
    result.update(replay_figures(args.rounds, args.placo_venv))
    _print(result, args.json)


def _print(result: dict, as_json: bool) -> None:
    if not as_json:
        for key, value in result.items():
            print(f"{key}: {value}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
