"""One jump (paper sec. V): plan, then stand, crouch, push off, fly, land and come to rest.

The phase machine (one record per phase, :data:`armswing.experiment.phases.PHASES`)::

    stand --(stand_s)--> crouch --(crouch_s)--> settle --(settle_s)--> jumping
    jumping --(no foot in contact)--> flight --(first contact)--> landing --(at rest)--> rest

Phase switches are decided by the simulated contacts; the plan's times only guard them
(a jump still in contact ``takeoff_guard_s`` after the planned take-off is reported as
failed to take off and handed to the landing controller). Each phase re-times the plan
from the moment it really began, and places it where the feet really are
(:mod:`armswing.experiment.references`), so early and late touch-downs are handled.

AS and NAS differ only in the arms: AS plans with the flywheel free and lets the WBC move
the arms; NAS plans with the flywheel locked and holds the arm joints at their posture.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from armswing.experiment.config import JumpConfig
from armswing.experiment.log import (
    LogWriter,
)
from armswing.experiment.perturbations import DelayLine, NoiseSource
from armswing.experiment.phases import (
    END_STATES,
    FALL,
    FIRST_PHASE,
    PHASES,
    RECORDED_SWITCHES,
    TIME_LIMIT,
    Check,
    Event,
    Exit,
    Phase,
    PhaseSpec,
    PhaseSwitch,
)
from armswing.experiment.references import (
    arm_reference_rad,
    ballistic_com_reference,
    blend_reference,
    flight_feet_references,
    posture_blend_rad,
    stance_com_reference,
)
from armswing.experiment.run_metadata import run_metadata
from armswing.experiment.tick_log import log_tick, torso_tilt_rad
from armswing.fslip.params import fslip_params_from_robot, swing_joint_sign
from armswing.fslip.plan import Plan
from armswing.fslip.planner import plan_jump
from armswing.robot.info import (
    ANGULAR_PITCH_ROW,
    ANGULAR_ROWS,
    JOINTS_Q,
)
from armswing.robot.robot import Robot, load_robot
from armswing.sim import MujocoBackend, SimConfig, standing_on_ground
from armswing.sim.backend import Backend, Observation, Push
from armswing.wbc import (
    CONTROLLER_PHASES,
    RELEASED,
    SOLVED_STATUSES,
    PhaseController,
    PointReference,
    References,
    RobotState,
)
from armswing.wbc.profiles import PhaseWbc
from armswing.wbc.scaling import RobotScale, scale_wbc

FELL_TILT_RAD = 1.0  # torso tilt beyond which the robot has fallen
FELL_COM_FRACTION = 0.5  # CoM below this fraction of its standing height: fallen
Progress = Callable[[float, float, str], None]  # (time_s, expected_end_s, phase)


@dataclass(frozen=True)
class JumpOutcome:
    """A finished run: its log, its metadata (``run.json``) and the plan it tracked."""

    log: LogWriter
    metadata: dict[str, Any]
    plan: Plan
    qpos_frames: np.ndarray  # (n, nq_mujoco) for rendering
    times_s: np.ndarray
    residuals: dict[str, np.ndarray] | None = None
    """Per tick, each constraint residual of the QP's solution (``WholeBodyQp.residuals``;
    nan on a fallback tick), when the run was made with ``check_residuals``."""


def make_plan(robot: Robot, config: JumpConfig) -> Plan:
    """The F-SLIP plan of a run (eqs. 1-16): flywheel free for AS, locked for NAS."""
    params = fslip_params_from_robot(robot)
    return plan_jump(
        params,
        config.height_m,
        config.distance_m,
        arm_swing=config.arm_swing,
        settings=config.planner_settings,
    )


def at_rest(
    com_velocity_m_s: np.ndarray,
    angular_momentum_n_m_s: np.ndarray,
    speed_threshold_m_per_s: float,
    momentum_threshold_n_m_s: float,
) -> bool:
    """Whether one tick is still: each of the CoM velocity's three components below
    ``speed_threshold_m_per_s`` and each of the centroidal angular momentum's three below
    ``momentum_threshold_n_m_s``, in absolute value."""
    return bool(
        np.max(np.abs(com_velocity_m_s)) < speed_threshold_m_per_s
        and np.max(np.abs(angular_momentum_n_m_s)) < momentum_threshold_n_m_s
    )


@dataclass
class _Loop:
    """What one run's loop carries from tick to tick: the log and its records, and what
    the phase machine's checks remember (the take-off's debounce, the rest's dwell)."""

    log: LogWriter
    capacity: int  # rows the log holds: the run stops at the last
    time_limit_s: float  # the run stops after this simulated time [s]
    switches: dict[str, float | None]  # run.json's phase_switch_times_s
    events: list[dict[str, Any]] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    residual_rows: list[dict[str, float] | None] = field(default_factory=list)
    tick: int = 0
    phase_label: str = FIRST_PHASE.value  # the log's phase of the latest row
    airborne_since_s: float | None = None  # the take-off's debounce: first airborne tick
    airborne_row: int = 0  # and its row
    rest_since_s: float | None = None  # the rest's dwell: first still tick
    apex_seen: bool = False
    touched_down: bool = False
    fall: dict[str, Any] | None = None

    @property
    def end_reason(self) -> str:
        """How the run ended: ``fell``, else ``rest`` once at rest, else ``timeout``."""
        if self.fall is not None:
            return "fell"
        return "rest" if self.switches[Phase.REST] is not None else "timeout"


class JumpRun:
    """The closed loop of one jump; :meth:`run` executes it (see the module docstring)."""

    def __init__(
        self,
        config: JumpConfig,
        plan: Plan | None = None,
        check_residuals: bool = False,
        backend: Backend | None = None,
    ) -> None:
        self.config = config
        self.check_residuals = check_residuals
        self.robot = robot = load_robot(config.robot, arm_mass_scale=config.arm_mass_scale)
        self.plan = plan if plan is not None else make_plan(robot, config)
        self.profile = config.controller_profile
        # The WBC's gains and weights scaled to this robot (armswing.wbc.scaling).
        self.robot_scale = RobotScale(robot.mass_kg, self.plan.params.leg_length_standing_m)
        self.controllers = {
            phase: PhaseController(
                robot,
                self.scaled(config.phase_wbc(phase)),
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
        self.flywheel_inertia = self.plan.params.flywheel_inertia_kg_m2
        self.t_jump_s = config.stand_s + config.crouch_s + config.settle_s
        self._feet_released = False
        """Whether this push-off's QP has released the feet (:meth:`_controller_contacts`)."""
        self._feet_down = False
        """Whether both feet have been down together in this landing (the same)."""
        self.phase_switches: list[PhaseSwitch] = []
        """The latest run's phase switches, in order (not in run.json: the log's ``phase``
        column and ``phase_switch_times_s`` keep the switches the outputs show)."""

    # ----------------------------------------------------------------- helpers
    def _foot_midpoint_xz(self) -> np.ndarray:
        left, right = (
            self.control_state.frame_placement_in_world(f).translation
            for f in self.robot.foot_frame_ids
        )
        mid = 0.5 * (left + right)
        return np.array([mid[0], mid[2]])

    def _references(self, phase: str, t_s: float) -> tuple[References, float, float]:
        """References of this tick, and the logged (planned flywheel angle, momentum)."""
        cfg, plan, robot = self.config, self.plan, self.robot
        standing_joints = self.standing_q[JOINTS_Q]
        if phase == Phase.STAND:
            return References(com=self._hold_com, posture_rad=standing_joints), 0.0, 0.0
        if phase == Phase.CROUCH:
            t = t_s - cfg.stand_s
            com = blend_reference(self._hold_com.position_m, self._crouch_com, t, cfg.crouch_s)
            fraction = t / cfg.crouch_s if cfg.crouch_s > 0 else 1.0
            posture = posture_blend_rad(standing_joints, self.crouch_q[JOINTS_Q], fraction)
            return References(com=com, posture_rad=posture), 0.0, 0.0
        if phase == Phase.JUMPING:
            t_plan = t_s - self.t_jump_s
            com, s = stance_com_reference(plan.jumping, t_plan, self._jump_offset, self._com_y)
            # Past the planned take-off (beyond the tick that reaches it) and the feet
            # still down: the flight's ballistic CoM.
            if t_plan > plan.jumping.end_s + 0.5 * cfg.control_dt_s:
                com = ballistic_com_reference(plan.flight, t_plan, self._jump_offset, self._com_y)
            r = float(s["leg_length_m"][0])
            p = plan.params
            stroke = (r - p.leg_length_crouch_m) / (p.leg_length_extended_m - p.leg_length_crouch_m)
            posture = posture_blend_rad(self.crouch_q[JOINTS_Q], self.extended_q[JOINTS_Q], stroke)
            theta = float(s["flywheel_angle_rad"][0])
            rate = float(s["flywheel_rate_rad_s"][0])
            if self.profile.flywheel_tracking_jumping and cfg.arm_swing:
                posture = arm_reference_rad(posture, robot.swing_mask, theta, self.swing_sign)
            refs = References(
                com=com,
                posture_rad=posture,
                pitch_momentum_rate_nm=float(s["flywheel_torque_nm"][0]),
                pitch_momentum_nms=self.flywheel_inertia * rate,
            )
            return refs, theta, self.flywheel_inertia * rate
        if phase == Phase.FLIGHT:
            t_plan = plan.takeoff_s + (t_s - self._t_takeoff)
            feet = flight_feet_references(plan, t_plan, self._feet_y_from_com)
            posture = self.extended_q[JOINTS_Q]
            return References(feet=feet, posture_rad=posture), 0.0, 0.0
        # Phase.LANDING
        t_plan = plan.touchdown_s + (t_s - self._t_touchdown)
        com, s = stance_com_reference(plan.landing, t_plan, self._landing_offset, self._com_y)
        theta = float(s["flywheel_angle_rad"][0])
        rate = float(s["flywheel_rate_rad_s"][0])
        posture = standing_joints
        torque = float(s["flywheel_torque_nm"][0]) if t_plan <= plan.landing.end_s else 0.0
        if self.profile.flywheel_tracking_landing and cfg.arm_swing:
            posture = arm_reference_rad(posture, robot.swing_mask, theta, self.swing_sign)
        refs = References(
            com=com,
            posture_rad=posture,
            pitch_momentum_rate_nm=torque,
            pitch_momentum_nms=self.flywheel_inertia * rate,
        )
        return refs, theta, self.flywheel_inertia * rate

    def _controller_contacts(
        self, phase: str, t_s: float, measured: tuple[bool, bool]
    ) -> tuple[bool, bool]:
        """The feet whose stance rows the QP holds this tick.

        Standing, crouching and the push-off: both (the feet are planted: a contact lost for a
        tick or two in the push-off is MuJoCo's soft contact, not a lift-off; the take-off
        releases them, :meth:`_may_release`). Once the push-off has released the feet, they
        stay released until the phase ends: a stance QP that is barely feasible again in a
        later tick must not plant feet already leaving, nor the soft contact's last touches
        plant one foot (docs/paper-notes.md, "Take-off: the release holds"). Flight: none.
        Landing: the measured contacts until both feet have been down together, then both,
        as in the push-off (a foot that lifts for a while in the landing is pressed back
        down rather than let go: docs/paper-notes.md, "Landing: both feet held once down").
        """
        if phase == Phase.FLIGHT or (phase == Phase.JUMPING and self._feet_released):
            return (False, False)
        if phase == Phase.LANDING and not self._feet_down and all(measured):
            self._feet_down = True
        if phase in (Phase.STAND, Phase.CROUCH, Phase.JUMPING) or (
            phase == Phase.LANDING and self._feet_down
        ):
            return (True, True)
        return (bool(measured[0]), bool(measured[1]))

    def _may_release(self, phase: str, t_s: float) -> bool:
        """Whether the QP may release the feet when none keeps them planted.

        In the second half of the planned push-off: there an infeasible stance QP means that
        the feet cannot stay on the ground with non-negative normal forces within the torque
        limits, which is the take-off (docs/paper-notes.md, "Take-off").
        """
        return phase == Phase.JUMPING and t_s - self.t_jump_s > 0.5 * self.plan.takeoff_s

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
        loop = _Loop(
            log=LogWriter(robot.joint_names, capacity),
            capacity=capacity,
            time_limit_s=expected_end + cfg.takeoff_guard_s + after_rest_s,
            switches={phase.value: None for phase in RECORDED_SWITCHES},
        )
        self.phase_switches = []
        obs = self.sim.reset(self.standing_q)
        self._update_states(obs)
        self._start_references()
        push = cfg.perturbation.push
        if push.enabled and not isinstance(push.at, str):
            self._schedule_push(float(push.at), obs.time_s, loop.events)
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

    def _start_references(self) -> None:
        """Where the references start, from the state at the reset: the CoM held standing,
        the plan placed at the feet, the feet's lateral offsets from the CoM."""
        robot, plan, cstate = self.robot, self.plan, self.control_state
        self._standing_com = self.state.com_position_in_world_m.copy()
        self._hold_com = PointReference(cstate.com_position_in_world_m.copy())
        self._com_y = float(self._hold_com.position_m[1])
        foot0 = self._foot_midpoint_xz()
        plan_start = plan.jumping.com_position_in_world_m[0]
        self._jump_offset = foot0 - plan.stance_foot_in_world_m
        self._crouch_com = np.array(
            [
                plan_start[0] + self._jump_offset[0],
                self._com_y,
                plan_start[1] + self._jump_offset[1],
            ]
        )
        soles_y = [cstate.frame_placement_in_world(f).translation[1] for f in robot.foot_frame_ids]
        self._feet_y_from_com = (soles_y[0] - self._com_y, soles_y[1] - self._com_y)
        self._t_takeoff = np.nan
        self._t_touchdown = np.nan
        self._landing_offset = np.zeros(2)

    # ---------------------------------------------------------- phase machine
    def _switch_before_control(
        self, loop: _Loop, phase: Phase, t_s: float, contacts: tuple[bool, bool]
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
        self, loop: _Loop, phase: Phase, t_s: float, contacts: tuple[bool, bool]
    ) -> Phase:
        """The end conditions, from the state this tick was logged with: a fall, then the
        phase's own after-log exits (at most one switch), then the run's time limit."""
        for exits in ((FALL,), PHASES[phase].exits_checked(Check.AFTER_LOG), (TIME_LIMIT,)):
            fired = self._first_exit(loop, exits, t_s, contacts)
            if fired is not None:
                phase = self._switch(loop, phase, *fired, t_s)
                if phase in END_STATES:
                    break
        return phase

    def _first_exit(
        self, loop: _Loop, exits: tuple[Exit, ...], t_s: float, contacts: tuple[bool, bool]
    ) -> tuple[Exit, float] | None:
        """The first of ``exits`` whose event happened, and the event's time [s]."""
        for exit_ in exits:
            event_s = self._event_time_s(loop, exit_.event, t_s, contacts)
            if event_s is not None:
                return exit_, event_s
        return None

    def _switch(self, loop: _Loop, phase: Phase, exit_: Exit, event_s: float, t_s: float) -> Phase:
        """Leave ``phase`` by ``exit_``: the event's actions, the switch kept
        (:attr:`phase_switches`) and a phase's first entry recorded (run.json's
        ``phase_switch_times_s``, at the event's time)."""
        next_phase = exit_.chosen(self._on_event(loop, exit_, event_s, t_s))
        if next_phase is Phase.JUMPING:
            self._feet_released = False  # each push-off starts planted
        self.phase_switches.append(PhaseSwitch(event_s, exit_.event, phase, next_phase))
        if next_phase in loop.switches and loop.switches[next_phase] is None:
            loop.switches[next_phase] = event_s
        return next_phase

    def _event_time_s(
        self, loop: _Loop, event: Event, t_s: float, contacts: tuple[bool, bool]
    ) -> float | None:
        """When ``event`` happened, if it has by this tick at ``t_s`` (else None)."""
        cfg = self.config
        half_tick = 0.5 * cfg.control_dt_s
        if event is Event.STAND_DONE:
            return t_s if t_s >= cfg.stand_s - half_tick else None
        if event is Event.CROUCH_DONE:
            return t_s if t_s >= cfg.stand_s + cfg.crouch_s - half_tick else None
        if event is Event.SETTLE_DONE:
            return t_s if t_s >= self.t_jump_s - half_tick else None
        if event is Event.TAKEOFF:
            return self._takeoff_s(loop, t_s, contacts)
        if event is Event.NO_TAKEOFF:
            late = t_s - self.t_jump_s > self.plan.takeoff_s + cfg.takeoff_guard_s
            return t_s if late else None
        if event is Event.TOUCHDOWN:
            landed = any(contacts) and t_s - self._t_takeoff >= cfg.touchdown_min_flight_s
            return t_s if landed else None
        if event is Event.AT_REST:
            return self._rest_since_s(loop, t_s)
        if event is Event.RECORDED_AFTER_REST:
            rest = loop.switches[Phase.REST]
            assert rest is not None  # recorded on entering the rest
            return t_s if t_s - rest >= cfg.rest_dwell_s + cfg.record_after_rest_s else None
        if event is Event.LANDING_TIMEOUT:
            return t_s if t_s - self._t_touchdown > cfg.timeout_after_touchdown_s else None
        if event is Event.FALL:
            loop.fall = self._fall(t_s, loop.phase_label)
            return t_s if loop.fall is not None else None
        if event is Event.TIME_LIMIT:
            over = t_s > loop.time_limit_s or loop.tick + 1 >= loop.capacity
            return t_s if over else None
        raise AssertionError(f"no check for the event {event!r}")

    def _takeoff_s(self, loop: _Loop, t_s: float, contacts: tuple[bool, bool]) -> float | None:
        """The take-off (debounced): the first tick of a stretch of ``takeoff_debounce_s``
        with no foot in contact in the second half of the planned push-off."""
        lifted = not any(contacts) and t_s - self.t_jump_s > 0.5 * self.plan.takeoff_s
        if not lifted:
            loop.airborne_since_s = None
        elif loop.airborne_since_s is None:
            loop.airborne_since_s = t_s
            loop.airborne_row = loop.log.n
        since = loop.airborne_since_s
        return (
            since if since is not None and t_s - since >= self.config.takeoff_debounce_s else None
        )

    def _rest_since_s(self, loop: _Loop, t_s: float) -> float | None:
        """The start of a rest that has held ``rest_dwell_s``: every component at rest,
        ``max(|vx|, |vy|, |vz|) < rest_speed_m_per_s`` (the CoM velocity) and
        ``max(|h_roll|, |h_pitch|, |h_yaw|) < rest_momentum_n_m_s`` (the centroidal angular
        momentum), per component so that the sagittal rest (vx, vz, pitch) is part of it."""
        still = at_rest(
            self.state.com_velocity_in_world_m_s,
            self.state.centroidal_momentum[ANGULAR_ROWS],
            self.config.rest_speed_m_per_s,
            self.config.rest_momentum_n_m_s,
        )
        cfg = self.config
        since = loop.rest_since_s
        loop.rest_since_s = since = (since if since is not None else t_s) if still else None
        return since if since is not None and t_s - since >= cfg.rest_dwell_s else None

    def _fall(self, t_s: float, phase_label: str) -> dict[str, Any] | None:
        """The fall's record (run.json ``result.fall``) if the robot has fallen, else None."""
        cfg, state = self.config, self.state
        tilt = torso_tilt_rad(state)
        com_height = state.com_position_in_world_m[2] - cfg.ground_height_m
        if not (
            tilt > FELL_TILT_RAD
            or com_height < FELL_COM_FRACTION * (self._standing_com[2] - cfg.ground_height_m)
        ):
            return None
        return {
            "time_s": t_s,
            "phase": phase_label,
            "torso_tilt_rad": tilt,
            "com_height_m": float(com_height),
            "reason": (
                f"torso tilt {tilt:.2f} rad > {FELL_TILT_RAD} rad"
                if tilt > FELL_TILT_RAD
                else f"CoM height {com_height:.3f} m below {FELL_COM_FRACTION} of standing"
            ),
        }

    def _on_event(self, loop: _Loop, exit_: Exit, event_s: float, t_s: float) -> str:
        """What happens at an exit's event; the phase that follows (a hook may choose it)."""
        cfg, events = self.config, loop.events
        push = cfg.perturbation.push
        event = exit_.event
        if event is Event.SETTLE_DONE:
            self.t_jump_s = t_s  # the push-off's plan starts now
        elif event is Event.TAKEOFF:
            # The rows of the airborne stretch are the flight's (the robot was airborne).
            self._t_takeoff = event_s
            loop.log.relabel("phase", loop.airborne_row, loop.log.n, Phase.FLIGHT.value)
            if loop.switches[Phase.FLIGHT] is None:  # the first take-off (of a series)
                if push.enabled and push.at == "takeoff":
                    self._schedule_push(event_s, t_s, events)
                if cfg.landing_step_m != 0.0:
                    self.sim.set_ground_height(cfg.ground_height_m + cfg.landing_step_m)
            self.on_takeoff(event_s, events)
        elif event is Event.NO_TAKEOFF:
            events.append(
                {
                    "time_s": t_s,
                    "kind": "no_takeoff",
                    "message": "still in contact after the planned take-off",
                }
            )
            self._begin_landing(t_s)
        elif event is Event.TOUCHDOWN:
            after = self.on_touchdown(t_s, events)
            if push.enabled and push.at == "touchdown" and not loop.touched_down:
                self._schedule_push(t_s, t_s, events)
            loop.touched_down = True
            return after
        return exit_.next_phase

    def _watch_apex(self, loop: _Loop, phase: Phase, t_s: float) -> None:
        """The flight's apex (the CoM's vertical velocity turns down): a push may be set there."""
        falling = self.state.com_velocity_in_world_m_s[2] <= 0.0
        if phase is Phase.FLIGHT and not loop.apex_seen and falling:
            loop.apex_seen = True
            push = self.config.perturbation.push
            if push.enabled and push.at == "apex":
                self._schedule_push(t_s, t_s, loop.events)

    def _control_and_log(
        self, loop: _Loop, spec: PhaseSpec, obs: Observation, contacts: tuple[bool, bool]
    ) -> np.ndarray:
        """This tick's references and controller for the phase, its row of the log; returns
        the torques the motors are sent [N m]."""
        t, cstate = obs.time_s, self.control_state
        references, theta_ref, momentum_ref = self._references(spec.references, t)
        controller_contacts = self._controller_contacts(spec.controller, t, contacts)
        solution = self.controller_for(spec.controller).compute(
            cstate,
            references,
            controller_contacts,
            release_if_infeasible=self._may_release(spec.controller, t),
        )
        hg_rate = float(
            cstate.centroidal_momentum_matrix[ANGULAR_PITCH_ROW] @ solution.qdd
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
            self._feet_released = True
            loop.events.append({"time_s": t, "kind": "contacts_released", "message": "take-off"})
        elif solution.status not in SOLVED_STATUSES:
            loop.events.append({"time_s": t, "kind": "qp_fallback", "message": solution.status})
        return sent_nm

    def scaled(self, phase_wbc: PhaseWbc) -> PhaseWbc:
        """A phase's controller with its gains and weights scaled to this robot."""
        return replace(phase_wbc, config=scale_wbc(phase_wbc.config, self.robot_scale))

    # ----------------------------------------------------------- series hooks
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
        self._begin_landing(t_s)
        return Phase.LANDING

    def _begin_landing(self, t_s: float) -> None:
        """The landing's plan starts now, placed where the feet are."""
        self._t_touchdown = t_s
        self._feet_down = False  # until both feet are down together
        self._landing_offset = self._foot_midpoint_xz() - self.plan.landing_foot_in_world_m

    def _update_states(self, obs: Observation) -> None:
        """The true state (log, end conditions) and the controller's view of it (noisy when
        the run has measurement noise)."""
        self.state.update(obs.q, obs.v)
        if self.noise is not None:
            self.control_state.update(*self.noise.corrupt(obs.q, obs.v))

    def _schedule_push(self, event_s: float, now_s: float, events: list[dict[str, Any]]) -> None:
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
            self._standing_com,
            self.t_jump_s,
            log,
            switches,
            events,
            fall,
            end_reason,
            wall_s,
        )


__all__ = [
    "JumpOutcome",
    "JumpRun",
    "make_plan",
]
