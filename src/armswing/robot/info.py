"""Quantities of a robot that the F-SLIP model (paper sec. II-A) is built from.

All are pure functions of a :class:`~armswing.robot.robot.Robot` and a configuration.
The F-SLIP "foot" is the midpoint of the two sole frames and its "leg" the segment
from there to the whole-body centre of mass (docs/paper-notes.md, "F-SLIP leg").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from armswing.robot.robot import Robot

PITCH = 1  # index of the pitch (y) axis in a 3-vector
ANGULAR_PITCH_ROW = 3 + PITCH  # row of the pitch angular momentum in a (6, nv) centroidal matrix


def _fresh(robot: Robot, q: np.ndarray) -> pin.Data:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    pin.centerOfMass(robot.model, data, q, False)
    return data


def foot_midpoint_in_world_m(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Midpoint of the two sole frames in world [m], shape (3,)."""
    data = _fresh(robot, q)
    left, right = (data.oMf[f].translation for f in robot.foot_frame_ids)
    return 0.5 * (left + right)


def leg_vector_in_world_m(robot: Robot, q: np.ndarray) -> np.ndarray:
    """F-SLIP leg: vector from the foot midpoint to the CoM in world [m], shape (3,)."""
    data = _fresh(robot, q)
    left, right = (data.oMf[f].translation for f in robot.foot_frame_ids)
    return np.asarray(data.com[0] - 0.5 * (left + right))


def leg_length_m(robot: Robot, q: np.ndarray) -> float:
    """F-SLIP leg length r [m] in the sagittal (x-z) plane: ``|(x_com - x_foot, z_com - z_foot)|``."""
    leg = leg_vector_in_world_m(robot, q)
    return float(np.hypot(leg[0], leg[2]))


def leg_angle_rad(robot: Robot, q: np.ndarray) -> float:
    """F-SLIP leg angle beta [rad] from the vertical, positive with the CoM ahead (+x) of the foot.

    This is the angle of eqs. (1)-(2): the spring force acts along (sin beta, cos beta).
    """
    leg = leg_vector_in_world_m(robot, q)
    return float(np.arctan2(leg[0], leg[2]))


def arms_pitch_inertia_about_com_kg_m2(robot: Robot, q: np.ndarray) -> float:
    """Rotational inertia [kg m^2] of all arm links about the pitch (y) axis through the whole-body CoM.

    ``I = sum_links (I_yy,link + m_link ((x - x_com)^2 + (z - z_com)^2))``, links as placed at ``q``.
    """
    data = _fresh(robot, q)
    com = data.com[0]
    total = 0.0
    for name in robot.config.arm_joints:
        jid = robot.model.getJointId(name)
        inertia_in_world = data.oMi[jid].act(robot.model.inertias[jid])
        offset = inertia_in_world.lever - com
        total += float(inertia_in_world.inertia[PITCH, PITCH])
        total += inertia_in_world.mass * float(offset[0] ** 2 + offset[2] ** 2)
    return total


def swing_pitch_momentum_per_rate_kg_m2(robot: Robot, q: np.ndarray) -> float:
    """Signed centroidal pitch momentum [kg m^2] per 1 rad/s of all swing joints together.

    With the base still and all swing joints turning together at 1 rad/s (other joints
    still), the pitch component of the centroidal angular momentum is
    ``h_pitch = sum(A_g[pitch, swing])`` (A_g: Pinocchio's centroidal momentum matrix,
    pitch about world +y). Its sign says which way the swing joints must turn for the
    flywheel of eq. (3) to turn about +y.
    """
    data = robot.model.createData()
    A = pin.computeCentroidalMap(robot.model, data, q)  # (6, nv)
    swing_v = 6 + np.flatnonzero(robot.swing_mask)
    return float(A[ANGULAR_PITCH_ROW, swing_v].sum())


def flywheel_inertia_kg_m2(robot: Robot, q: np.ndarray) -> float:
    """F-SLIP flywheel inertia I [kg m^2] (eq. 3): centroidal pitch momentum per unit swing rate.

    The flywheel of eq. (3) carries ``I theta_dot``, so
    ``I = |swing_pitch_momentum_per_rate_kg_m2|``.
    """
    return abs(swing_pitch_momentum_per_rate_kg_m2(robot, q))


def swing_acceleration_limit_rad_s2(robot: Robot, q: np.ndarray) -> float:
    """Largest swing-joint acceleration [rad/s^2] every swing joint's peak torque can give at ``q``.

    Each swing joint ``j`` accelerating alone needs ``tau_j = M_jj qdd_j`` (``M``: joint-space
    mass matrix, armature included), so the common bound is ``min_j tau_max_j / M_jj``.
    This is the flywheel acceleration bound of eq. (9).
    """
    M = pin.crba(robot.model, robot.model.createData(), q)  # (nv, nv)
    swing = np.flatnonzero(robot.swing_mask)
    diag = np.diag(M)[6 + swing]
    return float(np.min(robot.limits.torque_nm[swing] / diag))


@dataclass(frozen=True)
class FslipQuantities:
    """The robot-derived numbers the F-SLIP model needs (units in the names)."""

    mass_kg: float
    leg_length_standing_m: float
    leg_length_crouch_m: float
    leg_length_extended_m: float
    leg_angle_standing_rad: float
    com_height_standing_m: float
    arms_pitch_inertia_about_com_kg_m2: float
    flywheel_inertia_kg_m2: float
    flywheel_acceleration_limit_rad_s2: float
    flywheel_torque_limit_nm: float
    flywheel_rate_limit_rad_s: float
    arm_mass_kg: float


def arm_mass_kg(robot: Robot) -> float:
    """Total mass of the arm links [kg] (bodies moved by the arm joints)."""
    return float(
        sum(robot.model.inertias[robot.model.getJointId(n)].mass for n in robot.config.arm_joints)
    )


def fslip_quantities(robot: Robot) -> FslipQuantities:
    """F-SLIP-relevant quantities at the robot's standing, crouch and extended postures.

    Eq. (9) bounds the flywheel's acceleration by what the arms can do: theta_dd is at most
    the swing joints' acceleration limit (:func:`swing_acceleration_limit_rad_s2`), so with
    eq. (3) the flywheel torque is bounded by ``I * theta_dd_max``. (The sum of the shoulder
    torques overstates it: part of their reaction goes into the arms' linear momentum, not
    into the centroidal pitch momentum.) The rate limit (eq. 8) is the smallest no-load
    speed among the swing joints.
    """
    standing = robot.posture("standing")
    crouch = robot.posture("crouch")
    data = _fresh(robot, standing)
    inertia = flywheel_inertia_kg_m2(robot, standing)
    acceleration = swing_acceleration_limit_rad_s2(robot, standing)
    return FslipQuantities(
        mass_kg=robot.mass_kg,
        leg_length_standing_m=leg_length_m(robot, standing),
        leg_length_crouch_m=leg_length_m(robot, crouch),
        leg_length_extended_m=leg_length_m(robot, robot.posture("extended")),
        leg_angle_standing_rad=leg_angle_rad(robot, standing),
        com_height_standing_m=float(data.com[0][2]),
        arms_pitch_inertia_about_com_kg_m2=arms_pitch_inertia_about_com_kg_m2(robot, standing),
        flywheel_inertia_kg_m2=inertia,
        flywheel_acceleration_limit_rad_s2=acceleration,
        flywheel_torque_limit_nm=inertia * acceleration,
        flywheel_rate_limit_rad_s=float(robot.limits.speed_rad_s[robot.swing_mask].min()),
        arm_mass_kg=arm_mass_kg(robot),
    )
