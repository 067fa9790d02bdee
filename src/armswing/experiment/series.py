"""Jump series: the landing of one jump flows into the push-off of the next.

The paper names continuous jumping as the next step for swing arms. A series of N jumps
runs as one closed loop (:class:`SeriesRun`)::

    stand -> crouch -> jumping (jump 1, from rest) -> flight
          -> jumping (jump 2: the rebound, from the touch-down) -> flight -> ...
          -> jumping (jump N) -> flight -> landing (to rest, eqs. 14-16)

- **One stance between flights.** The stance of jump k+1 starts at the touch-down of
  jump k and ends at its take-off: one NLP (the jumping phase's, eqs. 1-11, with the
  capture-point landing of eqs. 12-13), started from the touch-down state instead of the
  crouched rest (the planner's :class:`~armswing.planning.interface.SeriesPlanner`; the
  F-SLIP one: :meth:`~armswing.fslip.planner.JumpPlanner.plan_rebound`). Only the last
  jump lands to rest (eqs. 14-16).
- **Replanned online.** At each take-off but the last, the next jump is planned from the
  touch-down state predicted from the measured take-off (the flight is ballistic: the
  measured CoM velocity, the planned leg at touch-down, the measured arm angle and rate),
  warm-started from the previous plan. Its budget is the time to that touch-down. The
  replan's wall time, budget and iterations are logged per jump (``replan`` events in
  run.json). When a replan fails, or misses its budget in ``realtime`` mode, the robot
  lands to rest on the current plan and the log says so (a ``fallback_landing`` event).
  In ``deterministic`` mode (the default) the wall time does not change the run, so the
  same config gives bit-identical logs.
- **Distance of a jump in a series**: from the feet's midpoint at the start of its stance
  to their midpoint at its touch-down (every series jump, the first included, plans its
  landing foot ``d`` ahead of its stance feet).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from armswing.errors import ArmswingError
from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome, JumpRun
from armswing.planning import JumpPlan, PlanTarget, planner_named
from armswing.robot.info import JOINTS_Q, JOINTS_V
from armswing.robot.robot import Robot, load_robot
from armswing.sim.backend import Backend
from armswing.wbc import PhaseController
from armswing.wbc.profiles import PhaseWbc, with_phase_settings

MAX_FLIGHT_PER_JUMP_S = 0.5
"""A bound on one flight's duration for the log's capacity [s] (about 0.3 s at 0.15 m)."""

SERIES_MIN_SPEED_M_S = 0.05
"""Between the first take-off and the last touch-down of a series the CoM speed must stay
above this: the robot does not come to rest between jumps (it is about 1.3 m/s at a
touch-down, and 0.05 m/s would take a second of standing to reach)."""


def flywheel_state(
    robot: Robot, q: np.ndarray, v: np.ndarray, reference_q: np.ndarray, sign: float
) -> tuple[float, float]:
    """The flywheel angle and rate (eq. 3) of the arms: the mean swing-joint angle from its
    posture, and rate, times the swing sign (inverse of ``arm_reference_rad``)."""
    swing = robot.swing_mask
    theta = sign * float(np.mean(q[JOINTS_Q][swing] - reference_q[JOINTS_Q][swing]))
    rate = sign * float(np.mean(v[JOINTS_V][swing]))
    return theta, rate


def predicted_touchdown(
    plan: JumpPlan,
    com_in_world_m: np.ndarray,
    com_velocity_in_world_m_s: np.ndarray,
    ground_height_m: float,
    flywheel: tuple[float, float],
    gravity_m_s2: float,
) -> tuple[np.ndarray, float]:
    """The touch-down state of the flight under way, relative to its landing feet, and the
    time until it [s].

    The feet land at the planned leg (the flight controller places them there from the
    CoM), so the CoM is at the plan's touch-down position relative to the landing foot;
    it arrives with the measured horizontal velocity and the vertical velocity of a
    ballistic fall from the measured height and vertical velocity to the planned
    touch-down height; the arms coast at their measured rate.
    """
    td = plan.landing(plan.touchdown_s).com.position_m
    rel = np.array([td[0], td[2]]) - np.array([plan.landing_foot_in_world_m[0], 0.0])
    z_now = float(com_in_world_m[2] - ground_height_m)
    vz_now = float(com_velocity_in_world_m_s[2])
    drop = max(z_now - float(rel[1]), 0.0)
    vz_td = -math.sqrt(vz_now**2 + 2.0 * gravity_m_s2 * drop)
    time_left_s = (vz_now - vz_td) / gravity_m_s2
    theta, rate = flywheel
    state = np.array(
        [
            rel[0],
            rel[1],
            float(com_velocity_in_world_m_s[0]),
            vz_td,
            theta + rate * time_left_s,
            rate,
        ]
    )
    return state, time_left_s


def rebound_wbc(config: JumpConfig) -> PhaseWbc:
    """The controller of a rebound stance (docs/paper-notes.md, "Jump series: the
    controller of a rebound stance"): the profile's jumping phase; in the ``armswing``
    profile with the landing phase's posture task, the settings of the ``rebound`` table
    of the package's phases.toml (a CoM task 30 times the push-off's, the pitch momentum
    corrected at 20 1/s, AS and NAS alike) and, with AS, the plan's flywheel tracked. The
    stance starts from a flight, the torso tilted, the arms swinging and the body turning:
    the CoM must follow the plan from there, and the pitch momentum be brought to the plan's.
    """
    jumping = config.phase_wbc("jumping")
    if config.controller_profile.name == "paper":
        return jumping
    landing = config.phase_wbc("landing")
    # The torso pitch bound of a push-off from rest is left out: it made NAS rebounds
    # worse (docs/paper-notes.md).
    pushing = tuple(t for t in jumping.tasks if t != "torso_bound")
    tasks = tuple(dict.fromkeys((*pushing, "posture")))
    cfg = replace(jumping.config, posture=landing.config.posture)
    tracking = config.arm_swing  # the arms follow the plan's flywheel, braked within range
    if tracking:
        cfg = with_phase_settings(cfg, "flywheel_tracking")
    cfg = with_phase_settings(cfg, "rebound")
    return replace(jumping, tasks=tasks, config=cfg, track_planned_flywheel=tracking)


def jump_index_of_rows(time_s: np.ndarray, stance_starts_s: Sequence[float]) -> np.ndarray:
    """(n,) int: the jump each row belongs to, 1-based: jump k+1 begins at the touch-down
    that starts its rebound stance (the rows before the first push-off are jump 1's)."""
    starts = np.asarray(sorted(stance_starts_s), dtype=float)
    return 1 + np.searchsorted(starts, np.asarray(time_s) + 1e-9, side="right")


def flight_windows(phase: np.ndarray) -> list[tuple[int, int]]:
    """(first row, first row after) of each stretch of ``flight`` rows, in order."""
    flying = np.asarray(phase) == "flight"
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flying.astype(int), [0]])))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def series_jumps(
    time_s: np.ndarray,
    phase: np.ndarray,
    com_z_m: np.ndarray,
    feet_x_m: np.ndarray,
    standing_com_z_m: float,
    stance_starts_s: Sequence[float],
    first_stance_s: float,
) -> list[dict[str, Any]]:
    """Per jump of a series: take-off and touch-down times, stance and flight durations,
    height (the flight's CoM apex above standing), distance (feet's midpoint from the start
    of the jump's stance to its touch-down) and HDMA (eq. 37 with these, per jump).

    Args:
        time_s, phase, com_z_m: The log's columns.
        feet_x_m: The feet's midpoint x per row.
        standing_com_z_m: The CoM height standing.
        stance_starts_s: When each rebound stance began (jump 2, 3, ...).
        first_stance_s: When the first push-off began.
    """
    starts = [first_stance_s, *stance_starts_s]
    out = []
    for k, (a, b) in enumerate(flight_windows(phase)):
        stance = starts[k] if k < len(starts) else math.nan
        i0 = int(np.searchsorted(time_s, stance - 1e-9)) if math.isfinite(stance) else 0
        land = min(b, len(time_s) - 1)
        height = float(com_z_m[a:b].max() - standing_com_z_m)
        distance = float(feet_x_m[land] - feet_x_m[i0])
        stance_s = float(time_s[a] - stance)
        flight_s = float(time_s[land] - time_s[a])
        out.append(
            {
                "jump": k + 1,
                "stance_start_s": float(stance),
                "takeoff_s": float(time_s[a]),
                "touchdown_s": float(time_s[land]),
                "stance_duration_s": stance_s,
                "flight_duration_s": flight_s,
                "height_m": height,
                "distance_m": distance,
                "hdma_m_per_s": math.hypot(height, distance) / (stance_s + flight_s),
            }
        )
    return out


def min_speed_between_m_s(
    time_s: np.ndarray, vx: np.ndarray, vz: np.ndarray, start_s: float, end_s: float
) -> float:
    """The smallest CoM speed (x-z) from ``start_s`` to ``end_s``: above
    :data:`SERIES_MIN_SPEED_M_S`, the robot never came to rest between jumps."""
    mask = (time_s >= start_s) & (time_s <= end_s)
    return float(np.hypot(vx[mask], vz[mask]).min()) if mask.any() else math.nan


class ReplanError(ArmswingError):
    """A series' replan gave no plan (infeasible, or made to fail)."""


class SeriesRun(JumpRun):
    """The closed loop of a jump series (see the module docstring): a :class:`JumpRun`
    with its hooks (``extra_time_s``, ``controller_for``, ``on_takeoff``, ``on_touchdown``)
    filled in; the run loop itself is the jump's.

    Args:
        config: The run's config; its :meth:`~JumpConfig.targets` are the jumps.
        backend: The simulator (default MuJoCo).
        check_residuals: As for :class:`JumpRun`.
    """

    def __init__(
        self, config: JumpConfig, backend: Backend | None = None, check_residuals: bool = False
    ) -> None:
        self.targets = config.targets()
        h, d = self.targets[0]
        robot = load_robot(config.robot, arm_mass_scale=config.arm_mass_scale)
        target = PlanTarget(robot, h, d, config.arm_swing, config.planner_settings)
        self.planner = planner_named(config.planner).series(target)
        first = self.planner.first(h, d)
        super().__init__(config, plan=first, check_residuals=check_residuals, backend=backend)
        self.rebound_controller = PhaseController(
            self.robot,
            self.scaled(rebound_wbc(config)),
            arm_swing=config.arm_swing,
            check_residuals=check_residuals,
        )
        self.jump_index = 1
        self.plans: list[JumpPlan] = [first]
        self._next_plan: JumpPlan | None = None
        self.replans: list[dict[str, Any]] = []
        self.stance_starts_s: list[float] = []
        """When each rebound stance began (the touch-downs that led into a next jump)."""

    def run(self, progress: Any = None) -> JumpOutcome:
        """Run the series; the log gains ``jump_index``, run.json a ``series`` record."""
        outcome = super().run(progress)
        log, meta = outcome.log, outcome.metadata
        t = log.column("time_s")
        log.add_column("jump_index", jump_index_of_rows(t, self.stance_starts_s))
        feet = 0.5 * (log.column("foot_left_x_m") + log.column("foot_right_x_m"))
        jumps = series_jumps(
            t,
            log.column("phase"),
            log.column("com_z_m"),
            feet,
            meta["com_height_standing_m"] + self.config.ground_height_m,
            self.stance_starts_s,
            meta["result"]["phase_switch_times_s"]["jumping"] or math.nan,
        )
        replans = {r["jump"]: r for r in self.replans}
        for jump, target in zip(jumps, self.targets, strict=False):
            jump["target_height_m"], jump["target_distance_m"] = target
            r = replans.get(jump["jump"])
            if r is not None:
                jump["replan"] = {k: v for k, v in r.items() if k != "jump"}
        touchdowns = [j["touchdown_s"] for j in jumps]
        meta["series"] = {
            "targets": [list(x) for x in self.targets],
            "jumps": jumps,
            "jumps_done": len(jumps),
            "fallback": any(e["kind"] == "fallback_landing" for e in meta["events"]),
            "replan_max_wall_s": max((r["wall_s"] for r in self.replans), default=None),
            "replans_within_budget": all(r["within_budget"] for r in self.replans),
            "min_speed_between_jumps_m_s": min_speed_between_m_s(
                t,
                log.column("com_vx_m_per_s"),
                log.column("com_vz_m_per_s"),
                jumps[0]["takeoff_s"] if jumps else math.nan,
                touchdowns[-1] if touchdowns else math.nan,
            ),
            "min_speed_threshold_m_s": SERIES_MIN_SPEED_M_S,
        }
        return outcome

    # ------------------------------------------------------------------ hooks
    def extra_time_s(self) -> float:
        """Each further jump: its rebound stance and a flight, with a margin."""
        per_jump = self.planner.rebound_duration_s + 2.0 * MAX_FLIGHT_PER_JUMP_S
        return (len(self.targets) - 1) * per_jump

    def start_stance(self, t_s: float) -> None:
        """The rebound of the next jump begins now: its plan starts here, placed where the
        feet are; the feet's stance rows start as they touch (both: then planted), and the
        arms follow the plan's flywheel with AS."""
        self.ctx.begin_push_off(t_s, rebound=True)
        self.stance_starts_s.append(t_s)

    def controller_for(self, phase: str) -> PhaseController:
        if phase == "jumping" and self.jump_index > 1:
            return self.rebound_controller
        return super().controller_for(phase)

    def replan(self, touchdown_state: np.ndarray, target: tuple[float, float]) -> JumpPlan:
        """The next jump's plan, at ``target`` (height, distance), from a predicted
        touch-down (a test may make it fail)."""
        h, d = target
        return self.planner.rebound(touchdown_state, h, d, warm_start=self.plans[-1])

    def on_takeoff(self, t_s: float, events: list[dict[str, Any]]) -> None:
        """Plan the next jump, if any, from the touch-down predicted now."""
        self._next_plan = None
        if self.jump_index >= len(self.targets):
            return
        cfg = self.config
        ground = cfg.ground_height_m + cfg.landing_step_m
        # The arms coast through the flight unless the flight controller brings them back
        # to their posture (the armswing profile's flight posture task).
        coasting = cfg.arm_swing and not self.profile.flight_posture
        flywheel = (
            flywheel_state(
                self.robot,
                self.control_state.q,
                self.control_state.v,
                self.extended_q,
                self.swing_sign,
            )
            if coasting
            else (0.0, 0.0)
        )
        touchdown, budget = predicted_touchdown(
            self.plan,
            self.control_state.com_position_in_world_m,
            self.control_state.com_velocity_in_world_m_s,
            ground,
            flywheel,
            self.plan.gravity_m_s2,
        )
        h, d = self.targets[self.jump_index]
        start = time.perf_counter()
        record: dict[str, Any] = {
            "jump": self.jump_index + 1,
            "time_s": t_s,
            "budget_s": budget,
            "predicted_touchdown_state": [float(x) for x in touchdown],
        }
        try:
            plan = self.replan(touchdown, (h, d))
            record["status"] = "ok"
            record["iterations"] = dict(plan.iterations)
        except ArmswingError as e:
            plan = None
            record["status"] = "failed"
            record["message"] = str(e).splitlines()[0]
        wall = time.perf_counter() - start
        record["wall_s"] = wall
        record["within_budget"] = wall <= budget
        if plan is not None and cfg.replan_mode == "realtime" and wall > budget:
            record["status"] = "over_budget"
            plan = None
        self.replans.append(record)
        events.append({"time_s": t_s, "kind": "replan", "message": record["status"], **record})
        self._next_plan = plan

    def on_touchdown(self, t_s: float, events: list[dict[str, Any]]) -> str:
        """Rebound into the next jump's stance, or land to rest on the current plan."""
        if self._next_plan is None:
            if self.jump_index < len(self.targets):
                events.append(
                    {
                        "time_s": t_s,
                        "kind": "fallback_landing",
                        "message": f"no plan for jump {self.jump_index + 1}: landing to rest",
                    }
                )
            return super().on_touchdown(t_s, events)
        self.plan = self._next_plan
        self.plans.append(self.plan)
        self._next_plan = None
        self.jump_index += 1
        self.start_stance(t_s)
        return "jumping"
