"""The sagittal whole-body model: a planar floating-base tree, left and right merged.

Why planar and merged: the paper's jump is sagittal and symmetric, and the planar program
(``3 + n`` coordinates, ``n`` the merged pitch joints) is small enough for the speed goal
(Purple's 0.15 m / 0.1 m jump in seconds cold, under a second warm, on one core).
Pinocchio has no CasADi bindings here, so the model is written in CasADi SX from the
Pinocchio model's data (docs/paper-notes.md, "Whole-body planner: sagittal model").

What is derived from the robot's Pinocchio model, at its ``standing`` posture:

- the **planar joints**: every revolute joint whose axis is +-y in the world at the
  standing posture. A joint off the centre plane is merged with its mirror image (the
  joint at ``(x, -y, z)``): one planar coordinate (the left joint's angle), the right
  joint driven alike, twice the inertia, the sum of the two torque limits. Joints on the
  centre plane (a torso pitch) stay single. Every other joint is frozen at its standing
  value (on iCub and Romeo the arms have no joint about y at standing: their arms are
  frozen, so the planar AS and NAS are the same program);
- the **planar bodies**: each planar joint carries every Pinocchio body below it up to
  the next planar joint (left and right together); the base carries the rest. Each has a
  mass, a CoM (x, z) and the inertia ``I_yy`` about its CoM, about the world y axis;
- the planar coordinates ``q = (x, z, pitch, q_1 .. q_n)``: the base origin in the world
  (x, z), the base pitch about y (0 standing), and the left joints' angles [rad].

Dynamics (Kane's form of Newton-Euler, projected on the planar coordinates)::

    ID(q, v, a) = sum_b J_cb^T m_b (J_cb a + Jd_cb v - g) + J_thb^T I_b thdd_b
                  + armature * a = M(q) a + h(q, v)

with ``J_cb`` the Jacobian of body b's CoM and ``J_thb`` of its angle. It equals
``S^T`` times Pinocchio's ``rnea`` with ``S`` the map from planar to 3D velocities
(tests/wholebody/test_model.py checks it to 1e-8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin

from armswing.errors import RobotModelError
from armswing.robot.info import (
    BASE_ANGULAR_V,
    BASE_LINEAR_V,
    BASE_NQ,
    BASE_NV,
    BASE_QUATERNION_Q,
    JOINTS_Q,
    PITCH,
)
from armswing.robot.robot import Robot

AXIS_TOL = 1e-9  # |axis . e_y| within this of 1: a joint about the world y axis
MIRROR_TOL_M = 1e-6  # joint origins within this of each other's mirror image: a left/right pair
BASE_COORDS = ("x", "z", "pitch")
N_BASE = len(BASE_COORDS)


@dataclass(frozen=True)
class PlanarBody:
    """One rigid body of the planar tree (its frame: world-aligned at the standing posture).

    Attributes:
        name: The Pinocchio joint that moves it (the left one of a merged pair), or ``base``.
        parent: Index of the parent planar body (-1 for the base).
        coordinate: Index of its planar coordinate in ``q`` (2: the base pitch).
        origin_in_parent_m: Its joint's origin (x, z) in the parent's frame [m].
        mass_kg: Mass (both sides of a merged pair).
        com_in_body_m: CoM (x, z) in its frame [m].
        inertia_yy_kg_m2: Inertia about its CoM about y [kg m^2].
    """

    name: str
    parent: int
    coordinate: int
    origin_in_parent_m: tuple[float, float]
    mass_kg: float
    com_in_body_m: tuple[float, float]
    inertia_yy_kg_m2: float


@dataclass(frozen=True)
class PlanarJoint:
    """One planar joint coordinate (a merged left/right pair or a single centre joint).

    Attributes:
        name: The left (or single) Pinocchio joint.
        partner: The mirrored Pinocchio joint, or None for a centre-plane joint.
        joint_index: Index in ``robot.joint_names`` of ``name``.
        partner_index: Index in ``robot.joint_names`` of ``partner`` (or -1).
        axis_sign: +1 if the joint turns about +y, -1 about -y.
        partner_ratio: The partner's angle change per unit of ``name``'s (+-1).
        lower_rad, upper_rad: The position range of the coordinate (both joints' ranges).
        peak_torque_nm: Sum of the two peak torques.
        no_load_speed_rad_s: No-load speed (the smaller of the two).
        armature_kg_m2: Sum of the two rotor inertias.
        is_arm: An arm joint of the config (held in NAS).
        standing_rad: Its angle at the standing posture.
    """

    name: str
    partner: str | None
    joint_index: int
    partner_index: int
    axis_sign: float
    partner_ratio: float
    lower_rad: float
    upper_rad: float
    peak_torque_nm: float
    no_load_speed_rad_s: float
    armature_kg_m2: float
    is_arm: bool
    standing_rad: float


def rot2(theta: Any) -> Any:
    """The x-z block of the rotation about y by ``theta``: ``[[c, s], [-s, c]]``."""
    c, s = ca.cos(theta), ca.sin(theta)
    return ca.vertcat(ca.horzcat(c, s), ca.horzcat(-s, c))


class SagittalModel:
    """The planar merged model of one robot, with its CasADi functions.

    Attributes:
        robot: The robot it was derived from.
        bodies: The planar bodies, parents first.
        joints: The planar joints (coordinates ``3 ..``), in body order.
        nq: Number of planar coordinates (= number of velocities).
        mass_kg: Total mass.
        gravity_m_s2: g (> 0).
        q_standing: (nq,) planar standing posture (base at its standing place, pitch 0).
        toe_in_foot_m, heel_in_foot_m: The sole's toe and heel points (x, z) in the foot
            body's frame [m] (the x-extremes of ``corners_in_foot_m``).
        foot_body: Index of the body carrying the soles.
        torso_body: Index of the body carrying the torso frame (0: the base).
        torso_pitch_standing_rad: The torso frame's pitch about world y at the standing
            posture.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        model = robot.model
        q_stand = robot.posture("standing")
        data = model.createData()
        pin.computeJointJacobians(model, data, q_stand)
        pin.framesForwardKinematics(model, data, q_stand)
        if not np.allclose(data.oMi[1].rotation, np.eye(3), atol=1e-12):
            raise RobotModelError(
                f"{robot.config.source_path}: the base is rotated at the standing posture; "
                "the sagittal model needs it world-aligned"
            )
        self._q3_standing = q_stand
        axis_y: dict[int, float] = {}
        for j in range(2, model.njoints):
            jac = pin.getJointJacobian(model, data, j, pin.LOCAL_WORLD_ALIGNED)
            axis = jac[3:, model.joints[j].idx_v]
            if abs(abs(axis[1]) - 1.0) < AXIS_TOL:
                axis_y[j] = float(np.sign(axis[1]))
        origin = {j: np.array(data.oMi[j].translation) for j in range(1, model.njoints)}
        mirror: dict[int, int | None] = {}
        for j in axis_y:
            p = origin[j]
            if abs(p[1] - origin[1][1]) < MIRROR_TOL_M:
                mirror[j] = None
                continue
            want = p * np.array([1.0, -1.0, 1.0]) + np.array([0.0, 2.0 * origin[1][1], 0.0])
            found = [
                k for k in axis_y if k != j and np.linalg.norm(origin[k] - want) < MIRROR_TOL_M
            ]
            if not found:
                raise RobotModelError(
                    f"{robot.config.source_path}: joint '{model.names[j]}' turns about y but "
                    "has no mirror image; the sagittal model needs a left/right symmetric robot"
                )
            mirror[j] = found[0]
        # Representatives: the single joints and the first of each pair (Pinocchio order).
        reps = [j for j in sorted(axis_y) if mirror[j] is None or j < (mirror[j] or 0)]
        rep_of = {j: j for j in reps}
        rep_of.update({mirror[j]: j for j in reps if mirror[j] is not None})  # type: ignore[misc]
        group: dict[int, int] = {1: 1}
        for j in range(2, model.njoints):
            group[j] = rep_of[j] if j in rep_of else group[model.parents[j]]
        body_of = {1: 0}
        body_of.update({r: i + 1 for i, r in enumerate(reps)})
        for j in reps:
            k = mirror[j]
            if k is not None and group[model.parents[k]] != group[model.parents[j]]:
                raise RobotModelError(
                    f"{robot.config.source_path}: joints '{model.names[j]}' and "
                    f"'{model.names[k]}' mirror each other but hang from different bodies"
                )
        bodies: list[PlanarBody] = []
        joints: list[PlanarJoint] = []
        for rep in [1, *reps]:
            members = [i for i in range(1, model.njoints) if group[i] == rep]
            if rep != 1 and mirror[rep] is not None:
                members += [i for i in range(1, model.njoints) if group[i] == mirror[rep]]
            mass = sum(model.inertias[i].mass for i in members)
            coms = [data.oMi[i].act(model.inertias[i].lever) for i in members]
            com = sum(model.inertias[i].mass * c for i, c in zip(members, coms, strict=True))
            com = com / mass if mass > 0 else origin[rep]
            inertia = 0.0
            for i, c in zip(members, coms, strict=True):
                rot = data.oMi[i].rotation
                inertia += float((rot @ model.inertias[i].inertia @ rot.T)[1, 1])
                inertia += model.inertias[i].mass * ((c[0] - com[0]) ** 2 + (c[2] - com[2]) ** 2)
            parent = -1 if rep == 1 else body_of[group[model.parents[rep]]]
            parent_origin = origin[1] if parent <= 0 else origin[[1, *reps][parent]]
            rel = origin[rep] - parent_origin if rep != 1 else np.zeros(3)
            bodies.append(
                PlanarBody(
                    name="base" if rep == 1 else model.names[rep],
                    parent=parent,
                    coordinate=2 if rep == 1 else N_BASE + len(joints),
                    origin_in_parent_m=(float(rel[0]), float(rel[2])),
                    mass_kg=float(mass),
                    com_in_body_m=(float(com[0] - origin[rep][0]), float(com[2] - origin[rep][2])),
                    inertia_yy_kg_m2=inertia,
                )
            )
            if rep != 1:
                joints.append(self._planar_joint(rep, mirror[rep], axis_y, q_stand))
        self.bodies = tuple(bodies)
        self.joints = tuple(joints)
        self.nq = N_BASE + len(joints)
        self.mass_kg = float(sum(b.mass_kg for b in bodies))
        self.gravity_m_s2 = float(-model.gravity.linear[2])
        self.joint_names = tuple(j.name for j in joints)
        foot = model.frames[robot.foot_frame_ids[0]]
        self.foot_body = body_of[group[foot.parentJoint]]
        torso = model.frames[robot.torso_frame_id]
        self.torso_body = body_of[group[torso.parentJoint]]
        rot = data.oMf[robot.torso_frame_id].rotation
        self.torso_pitch_standing_rad = math.atan2(float(rot[0, 2]), float(rot[2, 2]))
        foot_origin = origin[[1, *reps][self.foot_body]]
        corners = np.asarray(robot.config.corners_in_foot_m, dtype=float)
        placement = data.oMf[robot.foot_frame_ids[0]]
        world = np.array([placement.act(c) for c in corners])
        toe, heel = world[np.argmax(corners[:, 0])], world[np.argmin(corners[:, 0])]
        self.toe_in_foot_m = (float(toe[0] - foot_origin[0]), float(toe[2] - foot_origin[2]))
        self.heel_in_foot_m = (float(heel[0] - foot_origin[0]), float(heel[2] - foot_origin[2]))
        self.sole_length_m = float(toe[0] - heel[0])
        self.q_standing = np.concatenate(
            [[origin[1][0], origin[1][2], 0.0], [j.standing_rad for j in joints]]
        )
        self._build_functions()

    def _planar_joint(
        self, rep: int, partner: int | None, axis_y: dict[int, float], q_stand: np.ndarray
    ) -> PlanarJoint:
        robot, model = self.robot, self.robot.model
        i = robot.joint_names.index(model.names[rep])
        lo, hi = robot.position_lower_rad[i], robot.position_upper_rad[i]
        peak, w0 = robot.limits.torque_nm[i], robot.limits.speed_rad_s[i]
        arm = model.armature[BASE_NV + i]
        k, ratio = -1, 1.0
        if partner is not None:
            k = robot.joint_names.index(model.names[partner])
            ratio = axis_y[rep] * axis_y[partner]
            # q_k - qs_k = ratio (q_i - qs_i): the partner's range seen from q_i.
            qs_i, qs_k = q_stand[JOINTS_Q][i], q_stand[JOINTS_Q][k]
            ends = sorted(
                qs_i + ratio * (b - qs_k)
                for b in (robot.position_lower_rad[k], robot.position_upper_rad[k])
            )
            lo, hi = max(lo, ends[0]), min(hi, ends[1])
            peak = peak + robot.limits.torque_nm[k]
            w0 = min(w0, robot.limits.speed_rad_s[k])
            arm = arm + model.armature[BASE_NV + k]
        return PlanarJoint(
            name=model.names[rep],
            partner=None if partner is None else model.names[partner],
            joint_index=i,
            partner_index=k,
            axis_sign=axis_y[rep],
            partner_ratio=ratio,
            lower_rad=float(lo),
            upper_rad=float(hi),
            peak_torque_nm=float(peak),
            no_load_speed_rad_s=float(w0),
            armature_kg_m2=float(arm),
            is_arm=bool(robot.arm_mask[i]),
            standing_rad=float(q_stand[JOINTS_Q][i]),
        )

    # ---------------------------------------------------------------- kinematics
    def body_poses(self, q: Any) -> list[tuple[Any, Any]]:
        """Each body's origin (x, z) and angle in the world, as CasADi expressions of ``q``."""
        poses: list[tuple[Any, Any]] = []
        for b in self.bodies:
            if b.parent < 0:
                poses.append((q[0:2], q[2]))
                continue
            p_origin, p_angle = poses[b.parent]
            joint = self.joints[b.coordinate - N_BASE]
            angle = p_angle + joint.axis_sign * (q[b.coordinate] - joint.standing_rad)
            poses.append((p_origin + rot2(p_angle) @ ca.DM(b.origin_in_parent_m), angle))
        return poses

    def torso_pitch_rad(self, q: Any) -> Any:
        """The pitch about world y of the robot's torso frame (the frame whose pitch the
        push-off controller bounds): its body's angle plus the frame's standing pitch."""
        return self.torso_pitch_standing_rad + self.body_poses(q)[self.torso_body][1]

    def point_in_world(self, q: Any, body: int, point_in_body_m: tuple[float, float]) -> Any:
        """A point fixed to a body, (x, z) in the world [m]."""
        origin, angle = self.body_poses(q)[body]
        return origin + rot2(angle) @ ca.DM(point_in_body_m)

    def _build_functions(self) -> None:
        nq = self.nq
        q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
        poses = self.body_poses(q)
        g = ca.DM([0.0, -self.gravity_m_s2])
        tau: Any = ca.SX.zeros(nq)
        com: Any = ca.SX.zeros(2)
        momentum_lin: Any = ca.SX.zeros(2)
        coms, vels = [], []
        for b, (origin, angle) in zip(self.bodies, poses, strict=True):
            c = origin + rot2(angle) @ ca.DM(b.com_in_body_m)
            jc = ca.jacobian(c, q)  # (2, nq)
            jt = ca.jacobian(angle, q)  # (1, nq)
            vc = jc @ v
            acc = jc @ a + ca.jacobian(vc, q) @ v
            tau += jc.T @ (b.mass_kg * (acc - g)) + jt.T * (b.inertia_yy_kg_m2 * (jt @ a))
            com += b.mass_kg * c
            momentum_lin += b.mass_kg * vc
            coms.append(c)
            vels.append(vc)
        arm = ca.DM(np.concatenate([np.zeros(N_BASE), [j.armature_kg_m2 for j in self.joints]]))
        tau += arm * a
        com = com / self.mass_kg
        ang: Any = 0
        for b, c, vc, (_o, angle) in zip(self.bodies, coms, vels, poses, strict=True):
            r = c - com
            ang += b.mass_kg * (r[1] * vc[0] - r[0] * vc[1])
            ang += b.inertia_yy_kg_m2 * (ca.jacobian(angle, q) @ v)
        toe = self.point_in_world(q, self.foot_body, self.toe_in_foot_m)
        heel = self.point_in_world(q, self.foot_body, self.heel_in_foot_m)
        self.inverse_dynamics = ca.Function("id", [q, v, a], [tau], ["q", "v", "a"], ["tau"])
        self.body_momentum_fn = ca.Function(
            "body_momentum",
            [q, v],
            [ca.horzcat(*[b.mass_kg * vc for b, vc in zip(self.bodies, vels, strict=True)])],
        )  # (2, n_bodies): each body's linear momentum (x, z)
        self.com_fn = ca.Function("com", [q], [com])
        self.centroidal_fn = ca.Function(
            "centroidal", [q, v], [ca.vertcat(momentum_lin, ang)], ["q", "v"], ["h"]
        )
        self.toe_fn = ca.Function("toe", [q], [toe])
        self.heel_fn = ca.Function("heel", [q], [heel])
        self.toe_jacobian_fn = ca.Function("toe_jac", [q], [ca.jacobian(toe, q)])
        self.heel_jacobian_fn = ca.Function("heel_jac", [q], [ca.jacobian(heel, q)])

    # ---------------------------------------------------------------- numeric helpers
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) (nq, nq): the Jacobian of ID in a (exact: ID is linear in a)."""
        z = np.zeros(self.nq)
        h = np.array(self.inverse_dynamics(q, z, z)).ravel()
        return np.column_stack(
            [np.array(self.inverse_dynamics(q, z, e)).ravel() - h for e in np.eye(self.nq)]
        )

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """h(q, v) (nq,): Coriolis, centrifugal and gravity terms, ID(q, v, 0)."""
        return np.array(self.inverse_dynamics(q, v, np.zeros(self.nq))).ravel()

    def actuation(self) -> np.ndarray:
        """B (nq, nj): maps the planar joint torques to generalized forces."""
        out = np.zeros((self.nq, len(self.joints)))
        out[N_BASE:, :] = np.eye(len(self.joints))
        return out

    def arm_body_mask(self) -> np.ndarray:
        """(n_bodies,) booleans: the bodies an arm joint carries (and those below them)."""
        out = np.zeros(len(self.bodies), dtype=bool)
        for i, b in enumerate(self.bodies):
            own = b.parent >= 0 and self.joints[b.coordinate - N_BASE].is_arm
            out[i] = own or (b.parent >= 0 and out[b.parent])
        return out

    def arm_mask(self) -> np.ndarray:
        """(nj,) booleans: the planar joints that are arm joints."""
        return np.array([j.is_arm for j in self.joints], dtype=bool)

    def to_3d(self, q: np.ndarray) -> np.ndarray:
        """The Pinocchio configuration (nq_3d,) of a planar one (frozen joints standing)."""
        q3 = self._q3_standing.copy()
        q3[0], q3[2] = q[0], q[1]
        q3[BASE_QUATERNION_Q] = pin.Quaternion(
            pin.utils.rpyToMatrix(0.0, float(q[2]), 0.0)
        ).coeffs()
        for c, j in enumerate(self.joints):
            dq = q[N_BASE + c] - j.standing_rad
            q3[BASE_NQ + j.joint_index] = j.standing_rad + dq
            if j.partner_index >= 0:
                qs_k = self._q3_standing[BASE_NQ + j.partner_index]
                q3[BASE_NQ + j.partner_index] = qs_k + j.partner_ratio * dq
        return q3

    def from_3d(self, q3: np.ndarray) -> np.ndarray:
        """The planar configuration (nq,) of a sagittal Pinocchio one (base x, z, pitch and
        the left joints' angles; the right joints and the frozen ones are not read)."""
        rot = pin.Quaternion(np.asarray(q3[BASE_QUATERNION_Q], dtype=float)).toRotationMatrix()
        pitch = float(pin.rpy.matrixToRpy(rot)[1])
        joints = [q3[BASE_NQ + j.joint_index] for j in self.joints]
        return np.concatenate([[q3[0], q3[2], pitch], joints])

    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """S(q) (nv_3d, nq): Pinocchio's velocity (base twist in the base frame) of a planar
        velocity, ``v_3d = S(q) v``."""
        s_map = np.zeros((self.robot.nv, self.nq))
        rot_t = pin.utils.rpyToMatrix(0.0, float(q[2]), 0.0).T
        s_map[BASE_LINEAR_V, 0] = rot_t[:, 0]
        s_map[BASE_LINEAR_V, 1] = rot_t[:, 2]
        s_map[BASE_ANGULAR_V.start + PITCH, 2] = 1.0
        for c, j in enumerate(self.joints):
            s_map[BASE_NV + j.joint_index, N_BASE + c] = 1.0
            if j.partner_index >= 0:
                s_map[BASE_NV + j.partner_index, N_BASE + c] = j.partner_ratio
        return s_map

    def velocity_map_rate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``dS/dt v`` (nv_3d,): the 3D acceleration is ``S a + dS/dt v``."""
        c, s = np.cos(q[2]), np.sin(q[2])
        drot_t = np.array([[-s, 0.0, -c], [0.0, 0.0, 0.0], [c, 0.0, -s]])  # d(R^T)/dpitch
        out = np.zeros(self.robot.nv)
        out[BASE_LINEAR_V] = v[2] * drot_t @ np.array([v[0], 0.0, v[1]])
        return out
