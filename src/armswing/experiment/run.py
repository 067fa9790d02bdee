"""One jump (paper sec. V): plan, then stand, crouch, push off, fly, land and come to rest.

The phase machine (one record per phase, :data:`armswing.experiment.phases.PHASES`)::

    stand --(stand_s)--> crouch --(crouch_s)--> settle --(settle_s)--> jumping
    jumping --(no foot in contact)--> flight --(first contact)--> landing --(at rest)--> rest

Phase switches are decided by the simulated contacts; the plan's times only guard them
(a jump still in contact ``takeoff_guard_s`` after the planned take-off is reported as
failed to take off and handed to the landing controller). Each phase re-times the plan
from the moment it really began, and places it where the feet really are
(:mod:`armswing.experiment.phase_references`), so early and late touch-downs are handled.
The run reads the plan only through :class:`~armswing.planning.interface.JumpPlan`: any
planner of :data:`armswing.planning.PLANNERS` (the config's ``planner``) may have made it.

What the loop does each tick is the table's: the phase's record names its references,
its contacts and its exits (each exit's check and action); this module only runs them.
A jump series (:mod:`armswing.experiment.series`) is this run with its hooks
(:meth:`JumpRun.on_takeoff`, :meth:`JumpRun.on_touchdown`, :meth:`JumpRun.controller_for`,
:meth:`JumpRun.extra_time_s`); this module does not know it.

AS and NAS differ only in the arms: AS plans with the flywheel free and lets the WBC move
the arms; NAS plans with the flywheel locked and holds the arm joints at their posture.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from armswing.experiment.config import JumpConfig
from armswing.experiment.log import LogWriter
from armswing.experiment.perturbations import DelayLine, NoiseSource
from armswing.experiment.phase_context import (
    LoopState,
    PhaseContext,
    Postures,
    TickReferences,
)
from armswing.experiment.phase_events import FELL_COM_FRACTION, FELL_TILT_RAD, at_rest
from armswing.experiment.phases import (
    END_STATES,
    FALL,
    FIRST_PHASE,
    PHASES,
    RECORDED_SWITCHES,
    TIME_LIMIT,
    Check,
    Exit,
    Phase,
    PhaseSpec,
    PhaseSwitch,
)
from armswing.experiment.run_metadata import run_metadata
from armswing.experiment.tick_log import log_tick
from armswing.fslip.params import swing_joint_sign
from armswing.fslip.plan import Plan
from armswing.planning import JumpPlan, PlanTarget, planner_named
from armswing.planning.fslip import as_jump_plan
from armswing.robot.info import ANGULAR_PITCH_ROW, JOINTS_Q
from armswing.robot.robot import Robot, load_robot
from armswing.sim import MujocoBackend, SimConfig, standing_on_ground
from armswing.sim.backend import Backend, Observation, Push
from armswing.wbc import (
    CONTROLLER_PHASES,
    RELEASED,
    SOLVED_STATUSES,
    PhaseController,
    References,
    RobotState,
)
from armswing.wbc.overrides import phase_with_overrides
from armswing.wbc.profiles import PhaseWbc, whole_body_tracking
from armswing.wbc.scaling import RobotScale, scale_wbc

Progress = Callable[[float, float, str], None]  # (time_s, expected_end_s, phase)

_FALL_EXITS, _TIME_EXITS = (FALL,), (TIME_LIMIT,)
"""The end conditions checked in every phase, first and last (:meth:`JumpRun._switch_after_log`)."""
_AFTER_LOG_EXITS = {
    phase: (_FALL_EXITS, spec.exits_checked(Check.AFTER_LOG), _TIME_EXITS)
    for phase, spec in PHASES.items()
}
"""Each phase's exits checked after the log, in the order checked (gathered once)."""


@dataclass(frozen=True)
class JumpOutcome:
    """A finished run: its log, its metadata (``run.json``) and the plan it tracked."""

    log: LogWriter
    metadata: dict[str, Any]
    plan: JumpPlan
    qpos_frames: np.ndarray  # (n, nq_mujoco) for rendering
    times_s: np.ndarray
    residuals: dict[str, np.ndarray] | None = None
    """Per tick, each constraint residual of the QP's solution (``WholeBodyQp.residuals``;
    nan on a fallback tick), when the run was made with ``check_residuals``."""


def make_plan(robot: Robot, config: JumpConfig) -> JumpPlan:
    """The plan of a run, by the config's planner (:data:`armswing.planning.PLANNERS`;
    ``fslip``: the F-SLIP plan of eqs. 1-16, flywheel free for AS, locked for NAS)."""
    target = PlanTarget(
        robot,
        config.height_m,
        config.distance_m,
        config.arm_swing,
        config.planner_settings,
        highest=config.highest_jump,
    )
    return planner_named(config.planner).plan(target)


def _unchanged(phase: PhaseWbc) -> PhaseWbc:
    return phase


class JumpRun:
    """The closed loop of one jump; :meth:`run` executes it (see the module docstring).

    Args:
        config: The run's config.
        plan: The plan to track (a :class:`~armswing.planning.interface.JumpPlan`, or an
            F-SLIP :class:`~armswing.fslip.plan.Plan`); None: :func:`make_plan`'s.
        check_residuals: Keep each tick's QP constraint residuals.
        backend: The simulator (default MuJoCo).
    """

    def __init__(
        self,
        config: JumpConfig,
        plan: JumpPlan | Plan | None = None,
        check_residuals: bool = False,
        backend: Backend | None = None,
    ) -> None:
        self.config = config
        self.check_residuals = check_residuals
        self.robot = robot = load_robot(config.robot, arm_mass_scale=config.arm_mass_scale)
        jump_plan = as_jump_plan(plan) if plan is not None else make_plan(robot, config)
        self.profile = config.controller_profile
        # The WBC's gains and weights scaled to this robot (armswing.wbc.scaling).
        self.robot_scale = RobotScale(robot.mass_kg, jump_plan.leg_length_standing_m)
        # A plan that gives the whole-body references is tracked with the whole-body tasks.
        whole_body = jump_plan.push_off(0.0).extras.centroidal_momentum is not None
        tracking = whole_body_tracking if whole_body else _unchanged
        self.controllers = {
            phase: PhaseController(
                robot,
                # The run's own [wbc] settings stay on top of the whole-body tracking's.
                self.scaled(phase_with_overrides(tracking(config.phase_wbc(phase)), config.wbc)),
                arm_swing=config.arm_swing,
                check_residuals=check_residuals,
            )
            for phase in CONTROLLER_PHASES
        }
        self.controllers[Phase.CROUCH] = self.controllers[Phase.STAND]
        mismatch = config.perturbation.model
        self.sim: Backend = (
            backend
            if backend is not None
            else MujocoBackend(
                robot,
                SimConfig(
                    timestep_s=config.sim_timestep_s,
                    substeps=config.substeps,
                    ground_height_m=config.ground_height_m,
                    mass_scale=mismatch.mass_scale,
                    inertia_scale=mismatch.inertia_scale,
                    body_mass_scale=tuple(sorted(mismatch.body_mass_scale.items())),
                    friction=mismatch.friction,
                ),
            )
        )
        self.state = RobotState(robot)
        # The controller's view of the robot: the true state, or a noisy copy of it.
        noise = config.perturbation.noise
        self.noise = NoiseSource(noise, robot.nu) if noise.enabled else None
        self.control_state = RobotState(robot) if self.noise is not None else self.state
        self.delay = DelayLine(config.perturbation.delay_in_ticks(config.control_dt_s))
        self.standing_q = standing_on_ground(robot.posture("standing"), config.ground_height_m)
        self.crouch_q = robot.posture("crouch")
        self.extended_q = robot.posture("extended")
        self.swing_sign = swing_joint_sign(robot)
        self.ctx = PhaseContext(
            config=config,
            robot=robot,
            profile=self.profile,
            plan=jump_plan,
            state=self.state,
            control_state=self.control_state,
            postures=Postures(
                standing_rad=self.standing_q[JOINTS_Q],
                crouch_rad=self.crouch_q[JOINTS_Q],
                extended_rad=self.extended_q[JOINTS_Q],
                swing_mask=robot.swing_mask,
                swing_sign=self.swing_sign,
            ),
            t_jump_s=config.stand_s + config.crouch_s + config.settle_s,
        )
        """What the phases' references, contacts and checks read and write."""
        self.phase_switches: list[PhaseSwitch] = []
        """The latest run's phase switches, in order (not in run.json: the log's ``phase``
        column and ``phase_switch_times_s`` keep the switches the outputs show)."""

    @property
    def plan(self) -> JumpPlan:
        """The plan tracked (a series': its current jump's)."""
        return self.ctx.plan

    @plan.setter
    def plan(self, plan: JumpPlan) -> None:
        self.ctx.plan = plan

    @property
    def t_jump_s(self) -> float:
        """When the push-off's plan started [s]."""
        return self.ctx.t_jump_s

    # --------------------------------------------------------------------- run
    def run(self, progress: Progress | None = None) -> JumpOutcome:
        """Run the jump through the phases of :data:`~armswing.experiment.phases.PHASES`.

        Each tick: observe; leave the phase if one of its exits' events happened; compute
        the phase's references and control, and log the row; check the end conditions (a
        fall, the phase's own end, the time limit) on the same state; step the simulation.
        """
        cfg, robot, plan = self.config, self.robot, self.plan
        dt = cfg.control_dt_s
        expected_end = (
            self.t_jump_s + plan.touchdown_s + cfg.timeout_after_touchdown_s + self.extra_time_s()
        )
        after_rest_s = cfg.rest_dwell_s + cfg.record_after_rest_s
        capacity = int(np.ceil((expected_end + cfg.takeoff_guard_s + after_rest_s + 1.0) / dt))
        loop = LoopState(
            log=LogWriter(robot.joint_names, capacity),
            capacity=capacity,
            time_limit_s=expected_end + cfg.takeoff_guard_s + after_rest_s,
            switches={phase.value: None for phase in RECORDED_SWITCHES},
            phase_label=FIRST_PHASE.value,
        )
        self.phase_switches = []
        obs = self.sim.reset(self.standing_q)
        self._update_states(obs)
        self.ctx.start()
        push = cfg.perturbation.push
        if push.enabled and not isinstance(push.at, str):
            self.schedule_push(float(push.at), obs.time_s, loop.events)
        phase = FIRST_PHASE
        wall0 = time.perf_counter()
        while True:
            t, contacts = obs.time_s, obs.foot_contacts
            phase = self._switch_before_control(loop, phase, t, contacts)
            self._watch_apex(loop, phase, t)
            sent_nm = self._control_and_log(loop, PHASES[phase], obs, contacts)
            phase = self._switch_after_log(loop, phase, t, contacts)
            if phase in END_STATES:
                break
            if progress is not None and loop.tick % 50 == 0:
                progress(t, expected_end, PHASES[phase].log_label.value)
            obs = self.sim.step(sent_nm)
            self._update_states(obs)
            loop.tick += 1
        wall_s = time.perf_counter() - wall0
        metadata = self._metadata(
            loop.log, loop.switches, loop.events, loop.fall, loop.end_reason, wall_s
        )
        residuals = None
        if self.check_residuals:
            rows = loop.residual_rows
            keys = next((sorted(r) for r in rows if r is not None), [])
            residuals = {
                k: np.array([r[k] if r is not None else np.nan for r in rows]) for k in keys
            }
        return JumpOutcome(
            loop.log,
            metadata,
            self.plan,  # a series' last jump's
            np.array(loop.frames),
            loop.log.column("time_s").copy(),
            residuals,
        )

    # ---------------------------------------------------------- phase machine
    def _switch_before_control(
        self, loop: LoopState, phase: Phase, t_s: float, contacts: tuple[bool, bool]
    ) -> Phase:
        """The phase of this tick's control: the first of the phase's own exits that fires
        switches (then the next phase's exits wait for the next tick, unless the switch
        changes nothing the controller or the log sees)."""
        while True:
            spec = PHASES[phase]
            fired = self._first_exit(loop, spec.exits_checked(Check.BEFORE_CONTROL), t_s, contacts)
            if fired is None:
                return phase
            phase = self._switch(loop, phase, *fired, t_s)
            if phase in END_STATES or not spec.unseen_switch_to(PHASES[phase]):
                return phase

    def _switch_after_log(
        self, loop: LoopState, phase: Phase, t_s: float, contacts: tuple[bool, bool]
    ) -> Phase:
        """The end conditions, from the state this tick was logged with: a fall, then the
        phase's own after-log exits (at most one switch), then the run's time limit."""
        ctx = self.ctx
        for exits in _AFTER_LOG_EXITS[phase]:
            for exit_ in exits:  # the first exit whose event happened (_first_exit, inlined)
                event_s = exit_.detect(ctx, loop, t_s, contacts)
                if event_s is not None:
                    break
            else:
                continue
            phase = self._switch(loop, phase, exit_, event_s, t_s)
            if phase in END_STATES:
                break
        return phase

    def _first_exit(
        self, loop: LoopState, exits: tuple[Exit, ...], t_s: float, contacts: tuple[bool, bool]
    ) -> tuple[Exit, float] | None:
        """The first of ``exits`` whose event happened (its check), and the event's time [s]."""
        for exit_ in exits:
            event_s = exit_.detect(self.ctx, loop, t_s, contacts)
            if event_s is not None:
                return exit_, event_s
        return None

    def _switch(
        self, loop: LoopState, phase: Phase, exit_: Exit, event_s: float, t_s: float
    ) -> Phase:
        """Leave ``phase`` by ``exit_``: the exit's action (which may choose the next
        phase), the switch kept (:attr:`phase_switches`) and a phase's first entry recorded
        (run.json's ``phase_switch_times_s``, at the event's time)."""
        chosen = exit_.action(self, loop, event_s, t_s) if exit_.action is not None else None
        next_phase = exit_.chosen(chosen if chosen is not None else exit_.next_phase)
        if next_phase is Phase.JUMPING:
            self.ctx.feet_released = False  # each push-off starts planted
        self.phase_switches.append(PhaseSwitch(event_s, exit_.event, phase, next_phase))
        if next_phase in loop.switches and loop.switches[next_phase] is None:
            loop.switches[next_phase] = event_s
        return next_phase

    def _watch_apex(self, loop: LoopState, phase: Phase, t_s: float) -> None:
        """The flight's apex (the CoM's vertical velocity turns down): a push may be set there."""
        if loop.apex_seen or phase is not Phase.FLIGHT:
            return
        if self.state.com_velocity_in_world_m_s[2] <= 0.0:
            loop.apex_seen = True
            push = self.config.perturbation.push
            if push.enabled and push.at == "apex":
                self.schedule_push(t_s, t_s, loop.events)

    def _references(self, spec: PhaseSpec, t_s: float) -> TickReferences:
        """The references of this tick (the phase's record builds them), and the logged
        (planned flywheel angle, momentum)."""
        return spec.references(self.ctx, t_s)

    def _control_and_log(
        self, loop: LoopState, spec: PhaseSpec, obs: Observation, contacts: tuple[bool, bool]
    ) -> np.ndarray:
        """This tick's references and controller for the phase, its row of the log; returns
        the torques the motors are sent [N m]."""
        t, cstate = obs.time_s, self.control_state
        references, theta_ref, momentum_ref = self._references(spec, t)
        solution = self.controller_for(spec.controller).compute(
            cstate,
            references,
            spec.contacts(self.ctx, t, contacts),
            release_if_infeasible=spec.may_release(self.ctx, t),
        )
        # A_r qdd + Adot_r v (eq. 20's rate); ndarray.dot: the same BLAS dot as ``@`` for
        # two vectors, without matmul's (or np.dot's) dispatch.
        hg_rate = float(
            cstate.centroidal_momentum_matrix[ANGULAR_PITCH_ROW].dot(solution.qdd)
            + cstate.centroidal_drift[ANGULAR_PITCH_ROW]
        )
        # What the motors are sent this tick: the command of `delay` ticks ago.
        sent_nm = self.delay.push(solution.torques_nm)
        loop.phase_label = spec.log_label.value
        self._log_tick(
            loop.log,
            loop.phase_label,
            obs,
            contacts,
            solution.torques_nm,
            sent_nm,
            solution.qdd,
            references,
            theta_ref,
            momentum_ref,
            hg_rate,
            solution.status,
        )
        loop.frames.append(self.sim.render_frame())
        if self.check_residuals:
            loop.residual_rows.append(
                solution.residuals
                if solution.residuals is not None and solution.status in SOLVED_STATUSES
                else None
            )
        if solution.status == RELEASED:
            self.ctx.feet_released = True
            loop.events.append({"time_s": t, "kind": "contacts_released", "message": "take-off"})
        elif solution.status not in SOLVED_STATUSES:
            loop.events.append({"time_s": t, "kind": "qp_fallback", "message": solution.status})
        return sent_nm

    def scaled(self, phase_wbc: PhaseWbc) -> PhaseWbc:
        """A phase's controller with its gains and weights scaled to this robot."""
        return replace(phase_wbc, config=scale_wbc(phase_wbc.config, self.robot_scale))

    # ------------------------------------------------------------ the run's hooks
    def extra_time_s(self) -> float:
        """Simulated time beyond one jump that the run may need (a series' further jumps)."""
        return 0.0

    def controller_for(self, phase: str) -> PhaseController:
        """The controller of this tick (a series' rebound stance may have its own)."""
        return self.controllers[phase]

    def on_takeoff(self, t_s: float, events: list[dict[str, Any]]) -> None:
        """Called at each take-off (its first airborne tick); a jump series replans here."""

    def on_touchdown(self, t_s: float, events: list[dict[str, Any]]) -> str:
        """The phase after a touch-down: the landing to rest (a series may rebound into its
        next jump instead, :mod:`armswing.experiment.series`)."""
        self.ctx.begin_landing(t_s)
        return Phase.LANDING

    # ---------------------------------------------------- what events do to the world
    def schedule_push(self, event_s: float, now_s: float, events: list[dict[str, Any]]) -> None:
        """The configured push, ``offset_s`` after the event at ``event_s`` (not before now)."""
        push = self.config.perturbation.push
        start = max(event_s + push.offset_s, now_s)
        force = push.force_in_world_n()
        self.sim.add_push(Push(force, start, push.duration_s))
        events.append(
            {
                "time_s": start,
                "kind": "push",
                "message": f"{push.impulse_n_s:g} N s on the torso at {push.at!r}",
                "force_in_world_n": [float(f) for f in force],
                "duration_s": push.duration_s,
            }
        )

    def set_ground_height(self, height_m: float) -> None:
        """The floor moves to ``height_m`` (a landing step at take-off)."""
        self.sim.set_ground_height(height_m)

    # ------------------------------------------------------------ state, log, json
    def _update_states(self, obs: Observation) -> None:
        """The true state (log, end conditions) and the controller's view of it (noisy when
        the run has measurement noise)."""
        self.state.update(obs.q, obs.v)
        if self.noise is not None:
            self.control_state.update(*self.noise.corrupt(obs.q, obs.v))

    def _log_tick(
        self,
        log: LogWriter,
        phase: str,
        obs: Observation,
        contacts: tuple[bool, bool],
        tau_cmd: np.ndarray,
        tau_sent: np.ndarray,
        qdd_cmd: np.ndarray,
        refs: References,
        theta_ref: float,
        momentum_ref: float,
        hg_rate: float,
        status: str,
    ) -> None:
        """Write this tick's row (:func:`~armswing.experiment.tick_log.log_tick`): the true
        state (what :meth:`_update_states` computed), the observation, the command, the
        references and the solver's status."""
        log_tick(
            log,
            self.state,
            self.sim.actuators,
            self.robot.foot_frame_ids,
            phase,
            obs,
            contacts,
            tau_cmd,
            tau_sent,
            qdd_cmd,
            refs,
            theta_ref,
            momentum_ref,
            hg_rate,
            status,
        )

    def _metadata(
        self,
        log: LogWriter,
        switches: dict[str, float | None],
        events: list[dict[str, Any]],
        fall: dict[str, Any] | None,
        end_reason: str,
        wall_s: float,
    ) -> dict[str, Any]:
        """The run's ``run.json`` (:func:`~armswing.experiment.run_metadata.run_metadata`)."""
        return run_metadata(
            self.config,
            self.robot,
            self.plan,
            self.profile,
            self.controllers,
            self.robot_scale,
            self.ctx.standing_com_m,
            self.t_jump_s,
            log,
            switches,
            events,
            fall,
            end_reason,
            wall_s,
        )


__all__ = [
    "FELL_COM_FRACTION",
    "FELL_TILT_RAD",
    "JumpOutcome",
    "JumpRun",
    "Progress",
    "at_rest",
    "make_plan",
]
