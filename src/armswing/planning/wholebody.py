"""The whole-body optimiser (:mod:`armswing.wholebody`) behind the planners' interface.

:class:`WholeBodyJumpPlan` turns a :class:`~armswing.wholebody.plan.WholeBodyPlan` (the
optimum over the robot's sagittal rigid-body model, knot arrays) into the samples the run
loop tracks, in the plan's frame (x forward, z up, the start soles' midpoint at the origin):

- the CoM: the plan's position and velocity, and its acceleration ``sum f / m + g`` from the
  plan's ground forces (zero past the landing's end);
- the centroidal angular momentum: the plan's pitch momentum ``L_y`` and its rate, the
  moment of the ground forces about the CoM ``sum (p - c) x f`` (its y row); roll and yaw 0;
- every joint (:class:`~armswing.planning.interface.WholeBodyExtras`): the plan's merged
  sagittal joints on both sides, the others at the standing posture
  (:meth:`~armswing.wholebody.model.SagittalModel.to_3d`), with their velocities;
- the soles in flight: each sole frame's origin from Pinocchio's forward kinematics of the
  plan's configuration, minus the plan's CoM; velocity and acceleration by central finite
  differences over :data:`FINITE_DIFFERENCE_S`;
- the ground forces per foot: half the plan's toe and heel forces (the plan merges the two
  sides), world axes.

The swing angle the log keeps (``theta_ref``) is the shoulder's turn from its standing angle:
a whole-body plan has no flywheel, and its arms are in the joint references.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from armswing.errors import ConfigError
from armswing.fslip.params import fslip_params_from_robot
from armswing.planning.interface import (
    FlightSample,
    JumpPlan,
    PlanTarget,
    SeriesPlanner,
    StanceSample,
    WholeBodyExtras,
)
from armswing.robot.info import BASE_NV, JOINTS_Q
from armswing.robot.robot import Robot
from armswing.wbc import PointReference
from armswing.wbc.config import TorsoBoundGains
from armswing.wholebody import (
    Objective,
    SagittalModel,
    WholeBodyPlan,
    WholeBodyPlanner,
    WholeBodySettings,
)
from armswing.wholebody.model import N_BASE
from armswing.wholebody.reach import best_as_plan

NAME = "wholebody"
FINITE_DIFFERENCE_S = 1e-3
JUMP_OBJECTIVE = Objective.WORK
"""What the planner minimises for a target height and distance: the least positive joint
work (docs/paper-notes.md, "The whole-body plan a jump tracks")."""


PITCH_MARGIN_RAD = 0.05
CLOSED_LOOP_SETTINGS = WholeBodySettings(
    heel_lift=False,
    rest_over_soles=True,
    rate_regularization=1.0,
    acceleration_regularization=1e-3,
    pitch_bound_rad=TorsoBoundGains().bound_rad - PITCH_MARGIN_RAD,
)
"""The program of a jump the controller tracks: the soles flat until take-off (the
controller's push-off contacts are flat soles), the final rest's CoM above the soles (a
CoP at the toe is an equilibrium the controller cannot hold), the controls' changes
between intervals and the accelerations penalised (a plan's forces alternating from one
interval to the next, and a leg swung in the flight's last 30 ms, are not followed), the
torso's pitch :data:`PITCH_MARGIN_RAD` inside the push-off controller's torso bound (a NAS
plan pitched to 0.36 rad woke the bound's task, which pulled the torso back against the
plan and cost the take-off half its forward speed).
docs/paper-notes.md, "Tracking a whole-body plan in closed loop"."""

HIGHEST_SETTINGS = replace(
    CLOSED_LOOP_SETTINGS,
    min_normal_force_fraction=0.5,
    max_force_change_fraction=0.5,
    max_torque_change_fraction=0.2,
)
"""The program of the highest jump a run tracks: :data:`CLOSED_LOOP_SETTINGS` with the
soles pressed (at least 0.5 m g in every interval on the ground) and the controls'
changes bounded (each point's force by 0.5 m g, each torque by 0.2 of its peak, an interval
to the next). At the edge of the feasible set the optimum is otherwise bang-bang (the soles
unloaded into a free fall, forces and torques alternating), and no smoothing cost can help
there: the edge leaves no freedom. A target inside the set leaves the smoothing costs room,
so the target jumps keep :data:`CLOSED_LOOP_SETTINGS`.
docs/paper-notes.md, "A highest jump the controller can follow"."""


def _xz(vector_2: np.ndarray) -> np.ndarray:
    """A plan (x, z) vector as a 3-vector (x, 0, z)."""
    return np.array([float(vector_2[0]), 0.0, float(vector_2[1])])


@dataclass(frozen=True)
class WholeBodyJumpPlan:
    """A :class:`~armswing.wholebody.plan.WholeBodyPlan` as a
    :class:`~armswing.planning.interface.JumpPlan` (see the module docstring).

    Attributes:
        optimum: The whole-body plan.
        model: The sagittal model it was planned on.
        leg_length_standing_m: The robot's standing leg length (the WBC's scaling, as the
            F-SLIP plan gives it).
    """

    optimum: WholeBodyPlan
    model: SagittalModel
    leg_length_standing_m: float
    _data: Any = field(default=None, repr=False, compare=False)

    planner = NAME

    def __post_init__(self) -> None:
        object.__setattr__(self, "_data", self.model.robot.model.createData())

    # ------------------------------------------------------------- the plan's numbers
    @property
    def height_m(self) -> float:
        return float(self.optimum.apex_m)

    @property
    def distance_m(self) -> float:
        return float(self.optimum.distance_m)

    @property
    def arm_swing(self) -> bool:
        return bool(self.optimum.arm_swing)

    @property
    def takeoff_s(self) -> float:
        return self.optimum.takeoff_s

    @property
    def touchdown_s(self) -> float:
        return self.optimum.touchdown_s

    @property
    def end_s(self) -> float:
        return self.optimum.duration_s

    @property
    def gravity_m_s2(self) -> float:
        return float(-self.model.robot.model.gravity.linear[2])

    @property
    def crouch_com_in_world_m(self) -> np.ndarray:
        return np.array(self.optimum.com_position_in_world_m[0], dtype=float)

    @property
    def stance_foot_in_world_m(self) -> np.ndarray:
        return self._soles_midpoint_xz(self.optimum.q[0])

    @property
    def landing_foot_in_world_m(self) -> np.ndarray:
        return self._soles_midpoint_xz(self.optimum.q[-1])

    @property
    def takeoff_velocity_in_world_m_s(self) -> np.ndarray:
        return np.array(self.optimum.sample(self.takeoff_s).com_velocity_in_world_m_s)

    @property
    def iterations(self) -> Mapping[str, int]:
        return {"wholebody": int(self.optimum.solver.get("iterations", 0))}

    # ------------------------------------------------------------------- kinematics
    def _soles_in_world_m(self, q_planar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both sole frames' origins (3,) in world of a planar configuration."""
        robot = self.model.robot
        q3 = self.model.to_3d(q_planar)
        pin.framesForwardKinematics(robot.model, self._data, q3)
        left, right = (self._data.oMf[f].translation.copy() for f in robot.foot_frame_ids)
        return left, right

    def _soles_midpoint_xz(self, q_planar: np.ndarray) -> np.ndarray:
        left, right = self._soles_in_world_m(q_planar)
        mid = 0.5 * (left + right)
        return np.array([mid[0], mid[2]])

    def _extras(self, t_s: float) -> tuple[WholeBodyExtras, float]:
        """The whole-body extras at ``t_s`` and the shoulder's swing angle [rad]."""
        s = self.optimum.sample(t_s)
        q3 = self.model.to_3d(s.q)
        v3 = self.model.velocity_map(s.q) @ s.v
        c = s.com_position_in_world_m
        forces = (s.toe_force_n, s.heel_force_n)
        points = (s.toe_position_in_world_m, s.heel_position_in_world_m)
        moment = sum(
            (p[1] - c[1]) * f[0] - (p[0] - c[0]) * f[1] for p, f in zip(points, forces, strict=True)
        )
        airborne = s.phase == "flight" or t_s > self.end_s
        rate_y = 0.0 if airborne else float(moment)
        m = self.model.robot.mass_kg
        vc = s.com_velocity_in_world_m_s
        per_foot = np.array([_xz(0.5 * s.toe_force_n), _xz(0.5 * s.heel_force_n)])
        extras = WholeBodyExtras(
            posture_rad=np.array(q3[JOINTS_Q]),
            joint_velocity_rad_s=np.array(v3[BASE_NV:]),
            centroidal_momentum=np.array(
                [m * vc[0], 0.0, m * vc[1], 0.0, float(s.centroidal_momentum[2]), 0.0]
            ),
            centroidal_momentum_rate=np.array(
                [
                    float(np.sum([f[0] for f in forces])),
                    0.0,
                    float(np.sum([f[1] for f in forces])) - m * self.gravity_m_s2,
                    0.0,
                    rate_y,
                    0.0,
                ]
            ),
            contact_forces_n=(per_foot, per_foot.copy()),
        )
        arms = np.flatnonzero(self.model.arm_mask())
        swing = (
            float(s.q[N_BASE + arms[0]] - self.model.joints[arms[0]].standing_rad)
            if arms.size
            else 0.0
        )
        return extras, swing

    # ---------------------------------------------------------------- the samplers
    def _stance(self, t_s: float, start_s: float, end_s: float) -> StanceSample:
        t = min(max(t_s, start_s), end_s)
        s = self.optimum.sample(t)
        extras, swing = self._extras(t)
        assert extras.centroidal_momentum_rate is not None
        assert extras.centroidal_momentum is not None
        m = self.model.robot.mass_kg
        rate = extras.centroidal_momentum_rate
        acc = np.zeros(3) if t_s > end_s else np.array([rate[0], 0.0, rate[2]]) / m
        com = PointReference(
            position_m=_xz(s.com_position_in_world_m),
            velocity_m_s=_xz(s.com_velocity_in_world_m_s),
            acceleration_m_s2=acc,
        )
        return StanceSample(
            com=com,
            pitch_momentum_nms=float(extras.centroidal_momentum[4]),
            pitch_momentum_rate_nm=0.0 if t_s > end_s else float(rate[4]),
            swing_angle_rad=swing,
            leg_extension=0.0,
            extras=extras,
        )

    def push_off(self, t_s: float) -> StanceSample:
        return self._stance(t_s, 0.0, self.takeoff_s)

    def landing(self, t_s: float) -> StanceSample:
        return self._stance(t_s, self.touchdown_s, self.end_s)

    def flight(self, t_s: float) -> FlightSample:
        g = self.gravity_m_s2
        takeoff = self.optimum.sample(self.takeoff_s)
        x0, z0 = takeoff.com_position_in_world_m
        vx, vz = takeoff.com_velocity_in_world_m_s
        s = t_s - self.takeoff_s
        com = PointReference(
            position_m=np.array([x0 + vx * s, 0.0, z0 + vz * s - 0.5 * g * s * s]),
            velocity_m_s=np.array([vx, 0.0, vz - g * s]),
            acceleration_m_s2=np.array([0.0, 0.0, -g]),
        )
        h = FINITE_DIFFERENCE_S
        feet = [self._feet_from_com(t_s + k * h) for k in (-1, 0, 1)]
        references = tuple(
            PointReference(
                feet[1][side],
                (feet[2][side] - feet[0][side]) / (2 * h),
                (feet[2][side] - 2 * feet[1][side] + feet[0][side]) / (h * h),
            )
            for side in range(2)
        )
        extras, _ = self._extras(min(max(t_s, self.takeoff_s), self.touchdown_s))
        return FlightSample(com=com, feet_from_com=references, extras=extras)  # type: ignore[arg-type]

    def _feet_from_com(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Each sole minus the plan's CoM (x, 0, z) at ``t_s`` clipped to the flight."""
        s = self.optimum.sample(min(max(t_s, self.takeoff_s), self.touchdown_s))
        c = _xz(s.com_position_in_world_m)
        left, right = self._soles_in_world_m(s.q)
        return tuple(np.array([p[0] - c[0], 0.0, p[2] - c[2]]) for p in (left, right))  # type: ignore[return-value]

    # ---------------------------------------------------------------------- files
    def to_json(self) -> dict[str, Any]:
        o = self.optimum
        record = dict(o.summary())
        record.update(
            planner=NAME,
            takeoff_s=self.takeoff_s,
            touchdown_s=self.touchdown_s,
            duration_s=self.end_s,
            coordinate_names=list(o.coordinate_names),
            time_s=[float(t) for t in o.time_s],
            q=np.asarray(o.q).tolist(),
            v=np.asarray(o.v).tolist(),
            tau_nm=np.asarray(o.tau_nm).tolist(),
            toe_force_n=np.asarray(o.toe_force_n).tolist(),
            heel_force_n=np.asarray(o.heel_force_n).tolist(),
            com_position_in_world_m=np.asarray(o.com_position_in_world_m).tolist(),
            centroidal_momentum=np.asarray(o.centroidal_momentum).tolist(),
        )
        return record

    def save(self, path: str | Path) -> Path:
        """Write the plan as JSON (deterministic: sorted keys, full-precision floats)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), sort_keys=True, indent=1) + "\n")
        return path

    def plot(self, path: str | Path) -> Path:
        from armswing.planning.wholebody_plot import plot_whole_body_plan

        return plot_whole_body_plan(self.optimum, path)

    def summary(self) -> str:
        o = self.optimum
        vx, vz = self.takeoff_velocity_in_world_m_s
        return (
            f"planned whole-body {'AS' if o.arm_swing else 'NAS'} jump (least "
            f"{o.objective}) apex {o.apex_m:.4f} m, d = {o.distance_m:g} m: take-off velocity "
            f"({vx:.4f}, {vz:.4f}) m/s at t = {self.takeoff_s:.3f} s, flight "
            f"{self.touchdown_s - self.takeoff_s:.3f} s, rest at t = {self.end_s:.3f} s, "
            f"joint work {o.positive_work_j:.1f} J positive, {o.absolute_work_j:.1f} J |tau qd|; "
            f"IPOPT {o.solver.get('iterations', '?')} iterations in "
            f"{o.solver.get('solve_time_s', float('nan')):.2f} s"
        )


HIGHEST_MARGIN_M = 1e-3
"""The highest jump a run tracks is planned this far below the highest apex (the
F-SLIP planner's bisection tolerance): a target inside the feasible set, not on its edge."""


def without_smoothing(settings: WholeBodySettings) -> WholeBodySettings:
    """The program of ``settings`` with the smoothing costs of :data:`CLOSED_LOOP_SETTINGS`
    at the defaults (none on the controls' changes): the same variables and limits."""
    defaults = WholeBodySettings()
    return replace(
        settings,
        rate_regularization=defaults.rate_regularization,
        acceleration_regularization=defaults.acceleration_regularization,
    )


def highest_tracked_jump(
    planner: WholeBodyPlanner, distance_m: float, arm_swing: bool
) -> WholeBodyPlan:
    """The highest jump at ``distance_m`` a run tracks, in two stages:

    1. the highest apex within ``planner``'s limits (objective (a) of the program
       :func:`without_smoothing`: a smoothing cost in the apex objective would trade height
       for smoothness by a robot-dependent exchange rate); NAS the optimiser's, AS the
       better of its own start and the NAS optimum
       (:func:`~armswing.wholebody.reach.best_as_plan`), as ``armswing robot reach`` gives
       it under "the program the controller tracks";
    2. the jump a target of that height gets (:data:`JUMP_OBJECTIVE`, ``planner``'s own
       smoothing), :data:`HIGHEST_MARGIN_M` lower, started from stage 1's optimum.
    """
    top_planner = WholeBodyPlanner(planner.robot, without_smoothing(planner.settings))
    held = top_planner.highest_jump(distance_m, arm_swing=False)
    top = best_as_plan(top_planner, held, distance_m) if arm_swing else held
    return tracked_jump_below(planner, top_planner, top)


def tracked_jump_below(
    planner: WholeBodyPlanner, top_planner: WholeBodyPlanner, top: WholeBodyPlan
) -> WholeBodyPlan:
    """Stage 2 of :func:`highest_tracked_jump`: the jump ``planner`` plans for a target
    :data:`HIGHEST_MARGIN_M` below the apex of ``top`` (a highest jump of ``top_planner``,
    the program :func:`without_smoothing`), at its distance, AS or NAS as ``top``, started
    from it."""
    return planner.plan_from(
        top,
        float(top.distance_m),
        float(top.apex_m) - HIGHEST_MARGIN_M,
        JUMP_OBJECTIVE,
        bool(top.arm_swing),
        source=top_planner,
    )


class WholeBodyJumpPlanner:
    """The whole-body optimiser as a planner: the least joint work for a target
    (:data:`JUMP_OBJECTIVE`) under :data:`CLOSED_LOOP_SETTINGS`, or the highest jump
    (:func:`highest_tracked_jump`) under :data:`HIGHEST_SETTINGS`; AS with every joint
    free, NAS with the arms held."""

    name = NAME
    plans_series = False

    def __init__(self) -> None:
        self._planners: dict[tuple[int, bool], WholeBodyPlanner] = {}

    def _planner(self, robot: Robot, highest: bool) -> WholeBodyPlanner:
        key = (id(robot), highest)
        if key not in self._planners:
            if any(k[0] != id(robot) for k in self._planners):  # one robot's at a time
                self._planners = {}
            settings = HIGHEST_SETTINGS if highest else CLOSED_LOOP_SETTINGS
            self._planners[key] = WholeBodyPlanner(robot, settings)
        return self._planners[key]

    def plan(self, target: PlanTarget) -> JumpPlan:
        planner = self._planner(target.robot, target.highest)
        if target.highest:
            optimum = highest_tracked_jump(planner, target.distance_m, target.arm_swing)
        else:
            optimum = planner.plan(
                target.distance_m, target.height_m, JUMP_OBJECTIVE, arm_swing=target.arm_swing
            )
        params = fslip_params_from_robot(target.robot)
        return WholeBodyJumpPlan(optimum, planner.model, params.leg_length_standing_m)

    def series(self, target: PlanTarget) -> SeriesPlanner:
        raise ConfigError(
            "the wholebody planner plans single jumps only; plan a series with --planner fslip"
        )


__all__ = [
    "CLOSED_LOOP_SETTINGS",
    "FINITE_DIFFERENCE_S",
    "HIGHEST_MARGIN_M",
    "HIGHEST_SETTINGS",
    "JUMP_OBJECTIVE",
    "WholeBodyJumpPlan",
    "WholeBodyJumpPlanner",
    "highest_tracked_jump",
    "tracked_jump_below",
    "without_smoothing",
]
