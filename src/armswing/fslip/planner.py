"""The three-phase jump planner (paper sec. III): jumping NLP, flight, landing NLP -> Plan.

Usage::

    from armswing.robot.robot import load_robot
    from armswing.fslip import JumpPlanner, JumpTarget, fslip_params_from_robot

    planner = JumpPlanner(fslip_params_from_robot(load_robot()))
    plan = planner.plan(JumpTarget(height_m=0.15, distance_m=0.1), arm_swing=True)
    plan.sample(0.2).com_velocity_in_world_m_s

The target is the paper's motion height h (CoM apex above its standing height) and
distance d (CoM travel from the crouched rest to the final rest). The jumping NLP
carries the take-off velocity as variables with the ballistic flight and the
capture-point touchdown (eqs. 12-13) as constraints, so the take-off velocity of
eqs. (6)-(7) is the one that reaches the apex and puts the landing foot at ``x0 + d``.

The planner asks the transcription for each stance phase once, through one contract
(:mod:`armswing.fslip.stance`: a :class:`~armswing.fslip.stance.StanceRequest` in, a
:class:`~armswing.fslip.stance.StanceSolution` out); the first guesses are
:mod:`armswing.fslip.guesses`'. What stays here: the target and its reachable range, the
sequence stance -> flight -> landing, the fallback to the legs' speed limits, the errors.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from armswing.errors import ArmswingError, InfeasibleJumpError
from armswing.fslip.flight import FlightPhase, capture_point_m, landing_leg_angle_rad
from armswing.fslip.guesses import crouched_rest_state, jump_guess, landing_guess, rebound_guess
from armswing.fslip.model import NU, NX, fslip_accelerations, leg_geometry, spring_force_n
from armswing.fslip.params import FslipParams, PlannerSettings
from armswing.fslip.plan import Plan, StanceTrajectory
from armswing.fslip.stance import (
    StanceRequest,
    StanceSolution,
    build_solvers,
    foot_range_m,
    solve_stance,
)
from armswing.fslip.transcription import NlpResult, StancePhase


class InvalidJumpTargetError(ArmswingError, ValueError):
    """A jump target that is not a number, not finite, or negative."""


@dataclass(frozen=True)
class JumpTarget:
    """The jump asked for (paper sec. V: h = 0.15 m, d = 0.1 m).

    Attributes:
        height_m: Motion height h: CoM apex above its standing height [m], > 0.
        distance_m: Motion distance d: CoM horizontal travel from the initial rest to the
            final rest [m]; negative for a backward jump.
    """

    height_m: float = 0.15
    distance_m: float = 0.10

    def __post_init__(self) -> None:
        for name in ("height_m", "distance_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise InvalidJumpTargetError(f"jump {name} = {value!r} must be a number")
            if not math.isfinite(value):
                raise InvalidJumpTargetError(f"jump {name} = {value!r} must be a finite number")
        if self.height_m <= 0.0:
            raise InvalidJumpTargetError(f"jump height_m = {self.height_m!r} must be > 0")


@dataclass(frozen=True)
class ReachableRange:
    """Necessary bounds on reachable targets (a target outside cannot be planned).

    Attributes:
        height_max_m: Largest apex above standing: the leg force limit (plus the flywheel's
            tangential force) over the whole vertical stroke.
        distance_max_m: Largest distance at the requested height, from the energy the leg and
            the flywheel can inject, the leg-angle limit and the longest flight.
    """

    height_max_m: float
    distance_max_m: float


def reachable_range(
    params: FslipParams, settings: PlannerSettings, height_m: float
) -> ReachableRange:
    """Necessary bounds of the reachable target (docs/paper-notes.md, "Reachability")."""
    m, g = params.mass_kg, params.gravity_m_s2
    r_c, r_e = params.leg_length_crouch_m, params.leg_length_extended_m
    z0 = r_c * math.cos(params.leg_angle_crouch_rad)
    tangential_max = params.flywheel_torque_limit_nm / r_c
    az_max = (params.leg_force_limit_n + tangential_max) / m - g
    vz_max_sq = 2.0 * az_max * (r_e - z0)
    h_max = vz_max_sq / (2.0 * g) + r_e - params.com_height_standing_m
    b = settings.leg_angle_limit_rad
    work = params.leg_force_limit_n * params.stroke_m + params.flywheel_torque_limit_nm * 2.0 * b
    ke_max = work - m * g * (r_e * math.cos(b) - z0)
    vz_min = math.sqrt(2.0 * g * max(params.com_height_standing_m + height_m - r_e, 0.0))
    vx_max = math.sqrt(max(2.0 * ke_max / m - vz_min**2, 0.0))
    t_max = 2.0 * math.sqrt(
        2.0 * max(params.com_height_standing_m + height_m - r_e * math.cos(b), 0.0) / g
    )
    x0 = r_c * math.sin(params.leg_angle_crouch_rad)
    d_max = 2.0 * r_e * math.sin(b) - x0 + vx_max * t_max
    return ReachableRange(height_max_m=h_max, distance_max_m=d_max)


@dataclass(frozen=True)
class _Stance:
    """What a stance's plan starts from (:meth:`JumpPlanner._plan_from`): the phase, its
    start state ``x0`` (``(x, z, xd, zd, theta, thetad)``), the target, AS or NAS, the warm
    start, the x the jump's distance is measured from [m] and the first-guess builder."""

    phase: StancePhase
    x0: np.ndarray
    target: JumpTarget
    arm_swing: bool
    warm: dict[str, Any]
    start_com_x_m: float
    guess: Any


class JumpPlanner:
    """Plans AS and NAS jumps for one robot (its F-SLIP parameters) and planner settings.

    The NLPs of both stance phases are built on first use and cached (per parameters and
    settings); each :meth:`plan` solves them for a target, cold from a guess computed from
    the target, or warm from a previous plan of a neighbouring target.
    """

    def __init__(self, params: FslipParams, settings: PlannerSettings | None = None) -> None:
        self.params = params
        self.settings = settings if settings is not None else PlannerSettings()

    def build(self) -> None:
        """Build both NLPs and their solvers now (otherwise done on the first plan)."""
        build_solvers(tuple(StancePhase), self.params, self.settings)

    # ---------------------------------------------------------------- checks
    def check_reachable(self, target: JumpTarget) -> None:
        """Raise :class:`InfeasibleJumpError` if the target is beyond the necessary bounds."""
        reach = reachable_range(self.params, self.settings, target.height_m)
        if target.height_m > reach.height_max_m:
            raise InfeasibleJumpError(
                f"jump height {target.height_m:g} m is out of reach: the leg force limit "
                f"{self.params.leg_force_limit_n:.0f} N over the {self.params.stroke_m:.3f} m "
                f"stroke lifts the CoM at most {reach.height_max_m:.3f} m above standing; "
                f"reachable height in (0, {reach.height_max_m:.3f}] m"
            )
        if abs(target.distance_m) > reach.distance_max_m:
            raise InfeasibleJumpError(
                f"jump distance {target.distance_m:g} m is out of reach at height "
                f"{target.height_m:g} m: the leg force limit {self.params.leg_force_limit_n:.0f} N "
                f"and the leg angle limit {self.settings.leg_angle_limit_rad:g} rad allow at most "
                f"{reach.distance_max_m:.3f} m either way; reachable distance in "
                f"[{-reach.distance_max_m:.3f}, {reach.distance_max_m:.3f}] m"
            )

    def max_height_m(
        self, distance_m: float = 0.0, arm_swing: bool = True, tol_m: float = 1e-3
    ) -> float:
        """The highest jump [m] (apex above standing) the planner finds at a distance, within
        every limit of the transcription (the legs' speed limits included): bisection on the
        height between 0 and the necessary bound of :func:`reachable_range`, to ``tol_m``.

        Returns 0.0 if no jump at all (1 mm) is feasible at that distance.
        """
        plan = self.highest_plan(distance_m, arm_swing, tol_m)
        return 0.0 if plan is None else plan.height_m

    def highest_plan(
        self, distance_m: float = 0.0, arm_swing: bool = True, tol_m: float = 1e-3
    ) -> Plan | None:
        """The plan of the highest jump :meth:`max_height_m` finds (the bisection's last
        feasible plan, each solve warm-started from the previous feasible one); None if no
        jump is feasible at that distance."""
        lo = 0.0
        hi = reachable_range(self.params, self.settings, 1e-3).height_max_m
        warm: Plan | None = None
        while hi - lo > tol_m:
            mid = 0.5 * (lo + hi)
            try:
                warm = self.plan(JumpTarget(mid, distance_m), arm_swing, warm_start=warm)
            except InfeasibleJumpError:
                hi = mid
            else:
                lo = mid
        return warm

    def _plans_without_speed_limits(self, target: JumpTarget) -> bool:
        """Whether the target plans once the legs' speed limits are dropped."""
        free = JumpPlanner(dataclasses.replace(self.params, leg_speed=None), self.settings)
        try:
            free.plan(target, arm_swing=True)
        except InfeasibleJumpError:
            return False
        return True

    def _fail(
        self, phase: StancePhase, target: JumpTarget, result: NlpResult, speed_limited: bool
    ) -> None:
        reach = reachable_range(self.params, self.settings, target.height_m)
        limits = self.params.leg_speed
        if speed_limited and limits is not None and self._plans_without_speed_limits(target):
            joint = min(limits.joints, key=lambda j: j.no_load_speed_rad_s / j.path_rate_rad)
            raise InfeasibleJumpError(
                f"jump height {target.height_m:g} m, distance {target.distance_m:g} m is out of "
                f"reach of the legs' joint speeds: it plans without them, but no "
                f"{phase.value}-phase trajectory keeps every leg joint within "
                f"{self.settings.joint_speed_fraction:g} of its torque-speed curve (fastest "
                f"needed: {joint.name}, no-load {joint.no_load_speed_rad_s:g} rad/s; "
                f"{result.worst}); JumpPlanner.max_height_m gives the highest jump it plans"
            )
        raise InfeasibleJumpError(
            f"no {phase.value}-phase trajectory for height {target.height_m:g} m, distance "
            f"{target.distance_m:g} m within the limits: {result.worst} (IPOPT: "
            f"{result.status}) with {result.active}; necessary bounds: height <= "
            f"{reach.height_max_m:.3f} m, distance <= {reach.distance_max_m:.3f} m"
        )

    def foot_range_m(self) -> tuple[float, float]:
        """Where the foot (centre of pressure) may lie relative to the feet's midpoint, x [m]."""
        return foot_range_m(self.params, self.settings)

    def start_state(self) -> np.ndarray:
        """Crouched rest in world x (foot midpoint at x = 0): CoM at the crouch leg length and
        angle, at rest; theta at crouch."""
        return crouched_rest_state(self.params)

    def plan(
        self, target: JumpTarget, arm_swing: bool = True, warm_start: Plan | None = None
    ) -> Plan:
        """Plan a jump: jumping NLP, flight, landing NLP.

        Args:
            target: Motion height and distance.
            arm_swing: AS (True, flywheel torque free within eq. 9) or NAS (False, tau = 0).
            warm_start: A previous plan (same settings, same arm mode) whose solution and
                multipliers start the solver (replanning); otherwise a cold start.

        Raises:
            InfeasibleJumpError: the target is out of reach (checked before solving), or a
                phase has no trajectory within the limits (checked on the solution).
        """
        if not isinstance(target, JumpTarget):
            raise InvalidJumpTargetError(
                f"target must be a JumpTarget, got {type(target).__name__}"
            )
        return self._from_rest(target, arm_swing, self._warm(warm_start, arm_swing), True)

    def plan_series_start(self, target: JumpTarget, arm_swing: bool = True) -> Plan:
        """The first jump of a series: from the crouched rest like :meth:`plan`, but with
        the landing foot ``d`` ahead of the stance feet (the distance of a series jump)."""
        return self._from_rest(target, arm_swing, {}, False)

    def _from_rest(
        self, target: JumpTarget, arm_swing: bool, warm: dict[str, Any], from_com: bool
    ) -> Plan:
        """A jump from the crouched rest; the landing foot ``d`` ahead of the crouched CoM
        (``from_com``: the paper's jump, d from rest to rest) or of the stance feet."""
        self.check_reachable(target)
        x0 = self.start_state()
        return self._plan_from(
            _Stance(
                StancePhase.JUMPING,
                x0,
                target,
                arm_swing,
                warm,
                start_com_x_m=float(x0[0]) if from_com else 0.0,
                guess=lambda grid: jump_guess(
                    self.params, self.settings, grid, target.height_m, target.distance_m
                ),
            )
        )

    def build_rebound(self) -> None:
        """Build the rebound and landing solvers now, so that no replan pays for it."""
        build_solvers((StancePhase.REBOUND, StancePhase.LANDING), self.params, self.settings)

    def plan_rebound(
        self,
        touchdown_state: np.ndarray,
        target: JumpTarget,
        arm_swing: bool = True,
        warm_start: Plan | None = None,
    ) -> Plan:
        """Plan the next jump of a series from a touch-down state (docs/paper-notes.md,
        "Jump series"): one stance from the touch-down to the next take-off (the jumping
        phase's program, eqs. 1-11, with the capture-point landing of eqs. 12-13), its
        flight, and the landing phase to rest (eqs. 14-16) after it.

        Args:
            touchdown_state: (6,) ``(x, z, xd, zd, theta, thetad)`` at the touch-down, with
                x relative to the new stance (the feet's midpoint) and z above the ground.
            target: The next jump's height (apex above standing) and distance (from this
                stance's feet to the next landing's).
            arm_swing: AS or NAS (flywheel locked: theta and thetad are set to 0).
            warm_start: A previous plan of the series (its rebound, or its jumping phase).

        Raises:
            InfeasibleJumpError: no stance from this touch-down reaches the target.
        """
        if not isinstance(target, JumpTarget):
            raise InvalidJumpTargetError(
                f"target must be a JumpTarget, got {type(target).__name__}"
            )
        self.check_reachable(target)
        p = self.params
        x0 = np.array(touchdown_state, dtype=float)
        if x0.shape != (NX,) or not np.all(np.isfinite(x0)):
            raise InvalidJumpTargetError(
                f"touchdown_state must be {NX} finite numbers (x, z, xd, zd, theta, thetad), "
                f"got {touchdown_state!r}"
            )
        x0[4] = np.clip(x0[4], p.flywheel_angle_lower_rad, p.flywheel_angle_upper_rad)
        x0[5] = np.clip(x0[5], -p.flywheel_rate_limit_rad_s, p.flywheel_rate_limit_rad_s)
        if not arm_swing:
            x0[4:] = 0.0
        warm = self._warm(warm_start, arm_swing)
        if "rebound" not in warm and "jumping" in warm:
            warm = {**warm, "rebound": warm["jumping"]}
        return self._plan_from(
            _Stance(
                StancePhase.REBOUND,
                x0,
                target,
                arm_swing,
                warm,
                start_com_x_m=0.0,
                guess=lambda grid: rebound_guess(
                    self.params, self.settings, grid, x0, target.height_m, target.distance_m
                ),
            )
        )

    def _warm(self, warm_start: Plan | None, arm_swing: bool) -> dict[str, Any]:
        usable = (
            warm_start is not None
            and warm_start.arm_swing == arm_swing
            and warm_start.settings == self.settings
            and warm_start.params == self.params
        )
        return dict(warm_start.warm_start) if usable and warm_start is not None else {}

    def _plan_from(self, stance: _Stance) -> Plan:
        """The stance from ``stance.x0`` to take-off, the flight, the landing to rest.

        The landing foot is at ``start_com_x_m + d`` (the jump's distance from the start
        CoM for the jump from rest; from the stance feet for a series' rebound).

        First planned with the take-off on the extended leg and the legs' speed limits
        unconstrained; if that plan breaks a speed limit (or has no solution) and the robot
        has speed limits, planned again with them as constraints and the take-off leg
        length free (docs/paper-notes.md, "Leg speed limits"). A robot whose speed limits
        do not bind keeps the plan of the program without them, to the bit.
        """
        if self.params.leg_speed is None:
            return self._plan_stances(stance, speed_limited=False)
        try:
            plan = self._plan_stances(stance, speed_limited=False)
        except InfeasibleJumpError:
            pass
        else:
            if plan.solver["leg_speed_violation"] <= self.settings.constraint_check_tol:
                return plan
        return self._plan_stances(stance, speed_limited=True)

    def _plan_stances(self, stance: _Stance, speed_limited: bool) -> Plan:
        """:meth:`_plan_from` in one mode: with or without the legs' speed limits.

        The transcription is asked once per stance phase (:func:`solve_stance`): the stance
        to take-off, then, from the touch-down of its flight, the landing to rest.
        """
        prm, settings = self.params, self.settings
        phase, target, arm_swing, warm = stance.phase, stance.target, stance.arm_swing, stance.warm

        # ---- jumping phase (or a series' rebound stance)
        pj = np.array([target.height_m, target.distance_m, stance.start_com_x_m])
        jump = solve_stance(
            prm,
            settings,
            StanceRequest(
                phase, speed_limited, stance.x0, arm_swing, pj, stance.guess, warm.get(phase.value)
            ),
        )
        jr = jump.result
        if jr.max_violation > settings.constraint_check_tol:
            self._fail(phase, target, jr, speed_limited)
        js, ju, je = jump.states, jump.controls, jump.extras
        vx, vz, t_flight, z_td = (float(v) for v in je[:4])
        r_to = float(je[4]) if jump.speed_limited else prm.leg_length_extended_m

        # ---- flight phase
        g = prm.gravity_m_s2
        x_cp = float(capture_point_m(vx, z_td, g))  # eq. (13)
        beta_land = landing_leg_angle_rad(x_cp, r_to)  # eq. (12), consistent form
        landing_foot_x = stance.start_com_x_m + target.distance_m
        takeoff = js[-1]
        flight = FlightPhase(
            start_s=jump.grid.duration_s,
            duration_s=t_flight,
            takeoff_com_in_world_m=(float(takeoff[0]), float(takeoff[1])),
            takeoff_com_velocity_in_world_m_s=(float(takeoff[2]), float(takeoff[3])),
            leg_length_m=r_to,
            takeoff_leg_angle_rad=float(math.atan2(takeoff[0] - ju[-1, 2], takeoff[1])),
            landing_leg_angle_rad=beta_land,
            flywheel_angle_rad=float(takeoff[4]),
            flywheel_rate_rad_s=float(takeoff[5]),
            gravity_m_s2=g,
        )

        # ---- landing phase: from the touch-down to the rest of eqs. (14)-(16)
        touchdown = np.array(
            [-x_cp, z_td, vx, vz - g * t_flight, takeoff[4] + takeoff[5] * t_flight, takeoff[5]]
        )
        landing = solve_stance(
            prm,
            settings,
            StanceRequest(
                StancePhase.LANDING,
                speed_limited,
                touchdown,
                arm_swing,
                np.zeros(1),
                lambda grid: landing_guess(prm, settings, grid, touchdown),
                warm.get("landing"),
            ),
        )
        lr = landing.result
        if lr.max_violation > settings.constraint_check_tol:
            self._fail(StancePhase.LANDING, target, lr, speed_limited)

        solver: dict[str, Any] = {
            "jumping": _solver_record(jump),
            "landing": _solver_record(landing),
            "warm_started": bool(warm),
            "speed_limited": jump.speed_limited,
            "leg_speed_violation": max(jump.speed_violation, landing.speed_violation),
        }
        return Plan(
            height_m=float(target.height_m),
            distance_m=float(target.distance_m),
            arm_swing=bool(arm_swing),
            jumping=self._trajectory("jumping", jump, t0=0.0, foot_x=0.0),
            flight=flight,
            landing=self._trajectory(
                "landing", landing, t0=jump.grid.duration_s + t_flight, foot_x=landing_foot_x
            ),
            params=prm,
            settings=settings,
            cost_jumping=jr.cost,
            cost_landing=lr.cost,
            solver=solver,
            warm_start={phase.value: jr.raw, "landing": lr.raw},
        )

    def _trajectory(
        self, phase: str, solution: StanceSolution, t0: float, foot_x: float
    ) -> StanceTrajectory:
        """The stance phase's trajectory in world x (its frame's origin at ``foot_x``)."""
        p, k = self.params, self.settings.spring_stiffness_n_m
        states, controls, grid = solution.states, solution.controls, solution.grid
        leg = leg_geometry(states[:, 0] - controls[:, 2], states[:, 1])
        force = spring_force_n(k, controls[:, 0], leg.length_m)
        acc = fslip_accelerations(
            p.mass_kg, p.flywheel_inertia_kg_m2, leg, force, controls[:, 1], p.gravity_m_s2
        )
        pos = states[:, :2] + np.array([foot_x, 0.0])
        assert controls.shape[1] == NU
        return StanceTrajectory(
            phase=phase,
            time_s=t0 + np.linspace(0.0, grid.duration_s, grid.knots),
            com_position_in_world_m=pos,
            com_velocity_in_world_m_s=states[:, 2:4].copy(),
            com_acceleration_in_world_m_s2=np.stack([acc.xdd_m_s2, acc.zdd_m_s2], axis=-1),
            flywheel_angle_rad=states[:, 4].copy(),
            flywheel_rate_rad_s=states[:, 5].copy(),
            flywheel_torque_nm=controls[:, 1].copy(),
            rest_length_m=controls[:, 0].copy(),
            leg_force_n=np.asarray(force, dtype=float),
            cop_in_world_m=np.stack([controls[:, 2] + foot_x, np.zeros(grid.knots)], axis=-1),
            feet_midpoint_in_world_m=np.array([foot_x, 0.0]),
            flywheel_inertia_kg_m2=p.flywheel_inertia_kg_m2,
        )


def _solver_record(solution: StanceSolution) -> dict[str, Any]:
    """What a plan records of a stance phase's solve."""
    result = solution.result
    return {
        "status": result.status,
        "iterations": result.iterations,
        "wall_s": solution.wall_s,
        "max_violation": result.max_violation,
    }


def plan_jump(
    params: FslipParams,
    height_m: float = 0.15,
    distance_m: float = 0.10,
    arm_swing: bool = True,
    settings: PlannerSettings | None = None,
) -> Plan:
    """One-call planning: ``JumpPlanner(params, settings).plan(JumpTarget(h, d), arm_swing)``."""
    return JumpPlanner(params, settings).plan(JumpTarget(height_m, distance_m), arm_swing)
