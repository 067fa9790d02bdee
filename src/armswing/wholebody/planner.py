"""The whole-body jump planner: target in, :class:`WholeBodyPlan` out.

Usage::

    from armswing.robot.robot import load_robot
    from armswing.wholebody import Objective, WholeBodyPlanner

    planner = WholeBodyPlanner(load_robot())
    plan = planner.plan(distance_m=0.1, height_m=0.15, objective=Objective.ENERGY)
    best = planner.highest_jump(distance_m=0.1, arm_swing=False)
    plan.sample(0.3).com_velocity_in_world_m_s

Each program (objective x AS/NAS) is built once per planner and cached. A plan starts
from the F-SLIP plan of the same target (:mod:`armswing.wholebody.guess`), or warm from a
previous plan of the same program (its primal and multipliers).
"""

from __future__ import annotations

import math

import numpy as np

from armswing.errors import ArmswingError, InfeasibleJumpError
from armswing.robot.robot import Robot
from armswing.wholebody.guess import initial_guess
from armswing.wholebody.model import BASE_COORDS, N_BASE, SagittalModel
from armswing.wholebody.plan import WholeBodyPlan, joint_work_j
from armswing.wholebody.transcription import (
    PHASES,
    NlpSolution,
    Objective,
    WholeBodyNlp,
    WholeBodySettings,
)

SEED_HEIGHT_M = 0.05  # the highest jump starts from the least-energy jump of this height


class InvalidWholeBodyTargetError(ArmswingError, ValueError):
    """A whole-body target that is not a finite number (or a height not > 0)."""


def _check_number(name: str, value: object, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise InvalidWholeBodyTargetError(f"jump {name} = {value!r} must be a number")
    if not math.isfinite(float(value)):
        raise InvalidWholeBodyTargetError(f"jump {name} = {value!r} must be a finite number")
    if positive and value <= 0.0:
        raise InvalidWholeBodyTargetError(f"jump {name} = {value!r} must be > 0")
    return float(value)


class WholeBodyPlanner:
    """Plans whole-body jumps (AS and NAS) for one robot.

    Attributes:
        robot: The robot.
        model: Its sagittal model.
        settings: The program's settings.
        q_start: The start configuration (planar): the robot's crouch posture, at rest.
    """

    def __init__(self, robot: Robot, settings: WholeBodySettings | None = None) -> None:
        self.robot = robot
        self.model = SagittalModel(robot)
        self.settings = settings if settings is not None else WholeBodySettings()
        self.q_start = self.model.from_3d(robot.posture("crouch"))
        self._nlps: dict[tuple[Objective, bool], WholeBodyNlp] = {}

    def nlp(self, objective: Objective, arm_swing: bool) -> WholeBodyNlp:
        key = (objective, bool(arm_swing))
        if key not in self._nlps:
            self._nlps[key] = WholeBodyNlp(
                self.model, self.q_start, self.settings, objective, bool(arm_swing)
            )
        return self._nlps[key]

    # ---------------------------------------------------------------- planning
    def plan(
        self,
        distance_m: float,
        height_m: float | None = None,
        objective: Objective = Objective.ENERGY,
        arm_swing: bool = True,
        warm_start: WholeBodyPlan | None = None,
        guess: np.ndarray | None = None,
    ) -> WholeBodyPlan:
        """Solve one program.

        Args:
            distance_m: Soles' travel d [m].
            height_m: Apex above standing h [m] (required unless ``objective`` is APEX).
            objective: APEX (highest jump), WORK (least positive joint work) or ENERGY (eq. 11).
            arm_swing: AS (True) or NAS (arm joints held).
            warm_start: A previous plan of the same objective and arm mode to restart from.
            guess: A full primal vector to start from (else the F-SLIP guess).

        Raises:
            InvalidWholeBodyTargetError: a target that is not a finite number.
            InfeasibleJumpError: no trajectory within the limits was found.
        """
        if not isinstance(objective, Objective):
            raise InvalidWholeBodyTargetError(
                f"objective must be one of {[o.value for o in Objective]}, got {objective!r}"
            )
        d = _check_number("distance_m", distance_m, positive=False)
        if objective is Objective.APEX:
            h = None if height_m is None else _check_number("height_m", height_m, True)
        elif height_m is None:
            raise InvalidWholeBodyTargetError(
                f"the {objective.value} objective needs a target height_m (apex above standing)"
            )
        else:
            h = _check_number("height_m", height_m, positive=True)
        nlp = self.nlp(objective, arm_swing)
        warm = None
        if (
            warm_start is not None
            and warm_start.objective == objective.value
            and warm_start.arm_swing == bool(arm_swing)
        ):
            warm = warm_start.warm_start
        seed_h = h if h is not None else SEED_HEIGHT_M
        w0 = guess if guess is not None else initial_guess(nlp, seed_h, d, arm_swing)
        sol = nlp.solve(w0, np.array([seed_h, d]), warm)
        if not sol.success or sol.max_violation > self.settings.constraint_check_tol:
            target = f"height {h:g} m, " if h is not None else "the highest jump at "
            raise InfeasibleJumpError(
                f"no whole-body jump for {target}distance {d:g} m "
                f"({'AS' if arm_swing else 'NAS'}, {self.robot.config.name}) within the limits: "
                f"{sol.worst} violated by {sol.max_violation:.2g} (IPOPT: {sol.status})"
            )
        return self._to_plan(nlp, sol, h, d)

    def highest_jump(
        self, distance_m: float, arm_swing: bool = True, warm_start: WholeBodyPlan | None = None
    ) -> WholeBodyPlan:
        """The highest apex at a distance (objective a). Started warm from ``warm_start``,
        else from the least-energy jump of :data:`SEED_HEIGHT_M` (a feasible, smooth
        trajectory: the apex program is not convex, and a far guess stalls low)."""
        if warm_start is not None and warm_start.objective == Objective.APEX.value:
            return self.plan(distance_m, None, Objective.APEX, arm_swing, warm_start=warm_start)
        seed = self.plan(distance_m, SEED_HEIGHT_M, Objective.ENERGY, arm_swing)
        return self.plan(
            distance_m,
            None,
            Objective.APEX,
            arm_swing,
            guess=self._primal(seed, Objective.APEX, arm_swing),
        )

    def highest_jump_from(self, plan: WholeBodyPlan, distance_m: float) -> WholeBodyPlan:
        """The highest AS apex at a distance started from ``plan`` (any objective, AS or NAS:
        a NAS plan holds the arms at a posture the AS program allows)."""
        return self.plan(
            distance_m, None, Objective.APEX, True, guess=self._primal(plan, Objective.APEX, True)
        )

    def plan_from(
        self,
        start: WholeBodyPlan,
        distance_m: float,
        height_m: float | None,
        objective: Objective,
        arm_swing: bool,
        source: WholeBodyPlanner | None = None,
    ) -> WholeBodyPlan:
        """:meth:`plan` started from the plan ``start`` of another program (another
        objective, AS or NAS) of this planner, or of ``source``, a planner of the same
        variables (its settings change costs only, as the smoothing's weights do)."""
        guess = self._primal(start, objective, arm_swing, source)
        return self.plan(distance_m, height_m, objective, arm_swing, guess=guess)

    def _primal(
        self,
        plan: WholeBodyPlan,
        objective: Objective,
        arm_swing: bool,
        source_planner: WholeBodyPlanner | None = None,
    ) -> np.ndarray:
        """A primal vector of another program (same layout but its slacks) from a plan of
        this planner's (or ``source_planner``'s) programs."""
        source = (source_planner or self).nlp(Objective(plan.objective), plan.arm_swing)
        target = self.nlp(objective, arm_swing)
        w = np.zeros(target.n_w)
        for name, sl in target.index.items():
            if name in source.index:
                w[sl] = plan.warm_start["w"][source.index[name]]
        return w

    # ---------------------------------------------------------------- result
    def _to_plan(
        self, nlp: WholeBodyNlp, sol: NlpSolution, h: float | None, d: float
    ) -> WholeBodyPlan:
        model, w = self.model, sol.w
        durations = np.asarray(w[nlp.index["T"]], dtype=float)
        q = np.array([nlp.block(w, f"q{k}") for k in range(nlp.n_knots)])
        v = np.array([nlp.block(w, f"v{k}") for k in range(nlp.n_knots)])
        times = [0.0]
        phase_of: list[int] = []
        tau: list[np.ndarray] = []
        forces: dict[str, list[np.ndarray]] = {"toe": [], "heel": []}
        for p, phase in enumerate(PHASES):
            n = nlp.intervals[p]
            t0 = times[-1]
            for i in range(n):
                times.append(t0 + durations[p] * (i + 1) / n)
                phase_of.append(p)
                tau.append(nlp.peaks * nlp.block(w, f"u_{phase}_{i}"))
                for c in forces:
                    forces[c].append(
                        nlp.weight_n * nlp.block(w, f"f_{c}_{phase}_{i}")
                        if c in nlp.contacts[phase]
                        else np.zeros(2)
                    )
        t = np.array(times)
        dt = np.diff(t)
        acc = np.diff(v, axis=0) / np.where(dt > 0.0, dt, np.inf)[:, None]
        toe_f, heel_f = np.array(forces["toe"]), np.array(forces["heel"])
        tau_arr = np.array(tau).reshape(len(dt), nlp.nj)
        com = np.array([np.array(model.com_fn(qk)).ravel() for qk in q])
        hg = np.array(
            [np.array(model.centroidal_fn(qk, vk)).ravel() for qk, vk in zip(q, v, strict=True)]
        )
        gravity = np.array([0.0, -model.gravity_m_s2])
        positive, absolute = joint_work_j(tau_arr, np.diff(q, axis=0)[:, N_BASE:])
        return WholeBodyPlan(
            robot=self.robot.config.name,
            arm_swing=nlp.arm_swing,
            objective=nlp.objective.value,
            height_m=h,
            distance_m=d,
            apex_m=nlp.apex_m(w),
            coordinate_names=(*BASE_COORDS, *model.joint_names),
            joint_names=model.joint_names,
            phase_durations_s=durations,
            time_s=t,
            interval_phase=np.array(phase_of, dtype=int),
            q=q,
            v=v,
            a=acc,
            tau_nm=tau_arr,
            toe_force_n=toe_f,
            heel_force_n=heel_f,
            hold_tau_nm=nlp.peaks * nlp.block(w, "u_hold"),
            hold_toe_force_n=nlp.weight_n * nlp.block(w, "f_toe_hold"),
            hold_heel_force_n=nlp.weight_n * nlp.block(w, "f_heel_hold"),
            com_position_in_world_m=com,
            com_velocity_in_world_m_s=hg[:, :2] / model.mass_kg,
            com_acceleration_in_world_m_s2=(toe_f + heel_f) / model.mass_kg + gravity,
            centroidal_momentum=hg,
            toe_position_in_world_m=np.array([np.array(model.toe_fn(qk)).ravel() for qk in q]),
            heel_position_in_world_m=np.array([np.array(model.heel_fn(qk)).ravel() for qk in q]),
            cost=sol.cost,
            positive_work_j=positive,
            absolute_work_j=absolute,
            solver={
                "iterations": sol.iterations,
                "solve_time_s": sol.solve_time_s,
                "status": sol.status,
                "knots": nlp.n_knots,
                "variables": nlp.n_w,
                "constraints": len(nlp.lbg),
            },
            warm_start=dict(sol.raw),
        )
