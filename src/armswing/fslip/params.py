"""Parameters of the F-SLIP model (from a Robot) and settings of the jump planner: the one
home of every robot-derived F-SLIP quantity (leg, CoM, flywheel inertia and limits).

Two frozen dataclasses:

- :class:`FslipParams`: the numbers of eqs. (1)-(4) and the limits of eqs. (8)-(10) that
  come from the robot (mass, flywheel inertia, leg-length range, leg force, arm limits,
  friction). Build it with :func:`fslip_params_from_robot`.
- :class:`PlannerSettings`: the choices of the planner that the robot does not fix
  (knots, phase durations, cost weights ``c1``/``c2`` of eq. 11, spring stiffness ``k``
  of eq. 4, leg-angle limit, solver tolerances), with defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin

from armswing.errors import ConfigError
from armswing.fslip.leg_speed import LegJointSpeedLimit, LegSpeedLimits
from armswing.fslip.model import GRAVITY_M_S2
from armswing.robot.info import ANGULAR_PITCH_ROW, BASE_NV, JOINTS_Q, JOINTS_V, PITCH
from armswing.robot.robot import Robot


def _check_positive(owner: str, name: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{owner}.{name} = {value!r} must be a finite number")
    if value <= 0.0:
        raise ConfigError(f"{owner}.{name} = {value!r} must be > 0")


@dataclass(frozen=True)
class FslipParams:
    """F-SLIP model parameters and limits from the robot (units in the names).

    Attributes:
        mass_kg: Total mass m (eqs. 1-2).
        flywheel_inertia_kg_m2: Flywheel inertia I (eq. 3): centroidal pitch momentum of the
            swing joints per unit common swing rate.
        flywheel_torque_limit_nm: |tau| bound; with eq. (3) it is the flywheel acceleration
            bound of eq. (9), ``thetadd_u = -thetadd_l = tau_max / I``.
        flywheel_rate_limit_rad_s: ``thetad_u = -thetad_l`` of eq. (8).
        flywheel_angle_lower_rad, flywheel_angle_upper_rad: Range of theta (about world +y,
            zero at the standing posture) allowed by the swing joints' ranges; an addition to
            eqs. (8)-(9) (docs/paper-notes.md, "Flywheel angle bound").
        flywheel_angle_crouch_rad: theta at the crouched start.
        leg_length_crouch_m: Shortest leg (the crouch posture): the start of the jump.
        leg_length_extended_m: Longest leg (the extended posture): take-off and touchdown.
        leg_length_standing_m: Leg length standing.
        leg_angle_crouch_rad: Leg angle beta at the crouched start.
        com_height_standing_m: CoM height standing: the reference of the motion height h and
            the final height z^d of eq. (14).
        sole_x_min_m, sole_x_max_m: Extent of the soles along x at the crouched start (world,
            foot midpoint at x = 0): where the F-SLIP foot, the centre of pressure of the
            jumping phase, may lie (docs/paper-notes.md, "Foot = centre of pressure").
        leg_force_limit_n: Largest leg force Fs the leg joints give (both legs), the bound of
            eq. (4)'s force (docs/paper-notes.md, "Leg force bound").
        friction: mu of eq. (10).
        gravity_m_s2: g.
        leg_speed: The legs' speed and torque-speed limits along the extension (None: no
            speed limit, only ``leg_force_limit_n``).
    """

    mass_kg: float
    flywheel_inertia_kg_m2: float
    flywheel_torque_limit_nm: float
    flywheel_rate_limit_rad_s: float
    flywheel_angle_lower_rad: float
    flywheel_angle_upper_rad: float
    flywheel_angle_crouch_rad: float
    leg_length_crouch_m: float
    leg_length_extended_m: float
    leg_length_standing_m: float
    leg_angle_crouch_rad: float
    com_height_standing_m: float
    sole_x_min_m: float
    sole_x_max_m: float
    leg_force_limit_n: float
    friction: float
    gravity_m_s2: float = GRAVITY_M_S2
    leg_speed: LegSpeedLimits | None = None

    def __post_init__(self) -> None:
        for name in (
            "mass_kg",
            "flywheel_inertia_kg_m2",
            "flywheel_torque_limit_nm",
            "flywheel_rate_limit_rad_s",
            "leg_length_crouch_m",
            "leg_length_extended_m",
            "leg_length_standing_m",
            "com_height_standing_m",
            "leg_force_limit_n",
            "friction",
            "gravity_m_s2",
        ):
            _check_positive("FslipParams", name, getattr(self, name))
        for name in (
            "flywheel_angle_lower_rad",
            "flywheel_angle_upper_rad",
            "flywheel_angle_crouch_rad",
            "leg_angle_crouch_rad",
            "sole_x_min_m",
            "sole_x_max_m",
        ):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ConfigError(f"FslipParams.{name} = {value!r} must be a finite number")
        if not self.leg_length_crouch_m < self.leg_length_extended_m:
            raise ConfigError(
                f"FslipParams: leg_length_crouch_m = {self.leg_length_crouch_m} must be shorter "
                f"than leg_length_extended_m = {self.leg_length_extended_m}"
            )
        if not (
            self.leg_length_crouch_m <= self.com_height_standing_m <= self.leg_length_extended_m
        ):
            raise ConfigError(
                f"FslipParams: com_height_standing_m = {self.com_height_standing_m} must lie in "
                f"the leg-length range [{self.leg_length_crouch_m}, {self.leg_length_extended_m}]"
            )
        if not self.sole_x_min_m <= 0.0 <= self.sole_x_max_m:
            raise ConfigError(
                f"FslipParams: the sole range [{self.sole_x_min_m}, {self.sole_x_max_m}] m must "
                "contain the foot midpoint x = 0"
            )
        if not (
            self.flywheel_angle_lower_rad
            <= self.flywheel_angle_crouch_rad
            <= self.flywheel_angle_upper_rad
        ):
            raise ConfigError(
                f"FslipParams: flywheel_angle_crouch_rad = {self.flywheel_angle_crouch_rad} must "
                f"lie in [{self.flywheel_angle_lower_rad}, {self.flywheel_angle_upper_rad}]"
            )
        if self.leg_force_limit_n <= self.mass_kg * self.gravity_m_s2:
            raise ConfigError(
                f"FslipParams: leg_force_limit_n = {self.leg_force_limit_n:.1f} N cannot carry "
                f"the weight m g = {self.mass_kg * self.gravity_m_s2:.1f} N"
            )

    @property
    def weight_n(self) -> float:
        return self.mass_kg * self.gravity_m_s2

    @property
    def stroke_m(self) -> float:
        """Leg travel from crouch to extended [m]."""
        return self.leg_length_extended_m - self.leg_length_crouch_m


@dataclass(frozen=True)
class PlannerSettings:
    """Settings of the three-phase jump planner (paper sec. III), with defaults.

    Attributes:
        jump_knots, landing_knots: Knots of the trapezoidal transcription per stance phase.
        flight_knots: Samples of the (closed-form) flight phase stored in a Plan.
        jump_duration_s: Fixed duration of the jumping phase (crouched rest to take-off).
        landing_duration_s: Fixed duration of the landing phase (touchdown to rest).
        rebound_knots, rebound_duration_s: Knots and fixed duration of a jump series'
            stance from a touch-down to the next take-off (docs/paper-notes.md, "Jump
            series").
        c1: Weight of rdd^2 [1/(m/s^2)^2] in the cost eq. (11).
        c2: Weight of tau^2 [1/(N m)^2] in the cost eq. (11).
        spring_stiffness_n_m: k of eq. (4): the leg's series compliance.
        leg_angle_limit_rad: |beta| bound in stance (kinematic reach of the legs; an addition).
        sole_margin_m: The jumping-phase foot (centre of pressure) stays this far inside the
            soles' front and back edges.
        cop_rate_weight: Weight [1/(m/s)^2] of the CoP-rate term added to eq. (11).
        ipopt_tol, ipopt_constr_viol_tol: IPOPT tolerances.
        ipopt_max_iter: IPOPT iteration limit.
        constraint_check_tol: Largest constraint violation accepted when the solution is
            re-evaluated after the solve (units of each constraint: m, m/s, rad, N/(m g)).
        joint_speed_fraction: The plan keeps every leg joint within this fraction of its
            torque-speed curve (speeds scaled by it), leaving the controller headroom
            (docs/paper-notes.md, "Leg speed limits"); in (0, 1].
    """

    jump_knots: int = 25
    landing_knots: int = 25
    flight_knots: int = 20
    jump_duration_s: float = 0.25
    landing_duration_s: float = 0.6
    rebound_knots: int = 25
    rebound_duration_s: float = 0.3
    c1: float = 1.0
    c2: float = 5.0e-4
    spring_stiffness_n_m: float = 1.0e4
    leg_angle_limit_rad: float = 0.5
    sole_margin_m: float = 0.03
    cop_rate_weight: float = 1.0
    ipopt_tol: float = 1.0e-8
    ipopt_constr_viol_tol: float = 1.0e-9
    ipopt_max_iter: int = 300
    constraint_check_tol: float = 1.0e-6
    joint_speed_fraction: float = 0.7

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("knots") or f.name == "ipopt_max_iter":
                if isinstance(value, bool) or not isinstance(value, int) or value < 3:
                    raise ConfigError(
                        f"PlannerSettings.{f.name} = {value!r} must be an integer >= 3"
                    )
            elif f.name in ("c1", "c2", "cop_rate_weight"):
                if (
                    isinstance(value, bool)
                    or not isinstance(value, int | float)
                    or not (math.isfinite(value) and value >= 0.0)
                ):
                    raise ConfigError(
                        f"PlannerSettings.{f.name} = {value!r} must be a finite number >= 0"
                    )
            else:
                _check_positive("PlannerSettings", f.name, value)
        if self.joint_speed_fraction > 1.0:
            raise ConfigError(
                f"PlannerSettings.joint_speed_fraction = {self.joint_speed_fraction} must be "
                "in (0, 1]"
            )
        if self.leg_angle_limit_rad >= 0.5 * math.pi:
            raise ConfigError(
                f"PlannerSettings.leg_angle_limit_rad = {self.leg_angle_limit_rad} must be < pi/2"
            )


# ------------------------------------------------------------------------------------
# The robot-derived quantities of the F-SLIP model (paper sec. II-A). The F-SLIP "foot" is
# the midpoint of the two sole frames and its "leg" the segment from there to the
# whole-body centre of mass (docs/paper-notes.md, "F-SLIP leg"). Pure functions of a
# Robot and a configuration.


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
    swing_v = BASE_NV + np.flatnonzero(robot.swing_mask)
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
    diag = np.diag(M)[BASE_NV + swing]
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


def swing_joint_sign(robot: Robot) -> float:
    """+1 if a positive common rotation of the swing joints turns the flywheel positively about
    world +y (positive centroidal pitch momentum), else -1."""
    data = robot.model.createData()
    A = pin.computeCentroidalMap(robot.model, data, robot.posture("standing"))  # (6, nv)
    swing_v = BASE_NV + np.flatnonzero(robot.swing_mask)
    return 1.0 if float(A[ANGULAR_PITCH_ROW, swing_v].sum()) >= 0.0 else -1.0


def flywheel_angle_range_rad(robot: Robot) -> tuple[float, float]:
    """Range of the flywheel angle theta [rad] about world +y, zero at the standing posture.

    The swing joints turn together by ``sign * theta`` (:func:`swing_joint_sign`); the range is
    the intersection of their joint ranges measured from their standing angles.
    """
    sign = swing_joint_sign(robot)
    standing = robot.posture("standing")[JOINTS_Q]
    idx = np.flatnonzero(robot.swing_mask)
    lo = robot.position_lower_rad[idx] - standing[idx]
    hi = robot.position_upper_rad[idx] - standing[idx]
    if sign > 0:
        return float(lo.max()), float(hi.min())
    return float(-hi.min()), float(-lo.max())


def leg_force_limit_n(robot: Robot, posture: str = "crouch") -> float:
    """Largest leg force [N] the leg joints can hold at ``posture`` (both feet together).

    A vertical force ``F / 2`` at each sole frame (the ground carrying no moment) needs the
    joint torques ``tau = J_z^T F / 2`` (``J_z``: the sole frame's vertical Jacobian row
    over the joints, base fixed); the bound is the largest F with every ``|tau_j|`` within
    its peak torque. The deepest posture (crouch) has the longest moment arms, so its value
    bounds the force over the whole stroke (docs/paper-notes.md, "Leg force bound").
    """
    q = robot.posture(posture)
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    limits = []
    for fid in robot.foot_frame_ids:
        jz = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[2, JOINTS_V]  # (nu,)
        arm = np.abs(jz)
        used = arm > 1e-9
        limits.append(float(np.min(robot.limits.torque_nm[used] / arm[used])))
    return 2.0 * min(limits)


LEG_SPEED_FIT_DEGREE = 5
LEG_SPEED_SAMPLES = 41


def _foot_torque_per_force(robot: Robot, q: np.ndarray) -> np.ndarray:
    """``|J_z|^T / 2`` [N m / N] per joint (nu,): the torque that holds a vertical leg force
    F shared by the two soles (the larger of the two feet's, joint by joint)."""
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    arms = [
        np.abs(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[2, JOINTS_V])
        for fid in robot.foot_frame_ids
    ]
    return 0.5 * np.maximum(arms[0], arms[1])


def leg_speed_limits(robot: Robot) -> LegSpeedLimits:
    """The legs' speed and torque-speed limits along the crouch-to-extended posture path.

    Samples the path ``q(s) = q_crouch + s (q_extended - q_crouch)``, s in [0, 1]: the leg
    length ``r(s)`` and its rate ``rho = dr/ds`` (central differences), and per moving
    joint the torque per unit leg force ``a(s)`` (as :func:`leg_force_limit_n`); fits
    ``rho`` and each ``a`` as polynomials in r (docs/paper-notes.md, "Leg speed limits").

    Raises:
        ConfigError: the leg does not lengthen all along the path (the extended posture
            must be reached from the crouch by extending the legs).
    """
    crouch, extended = robot.posture("crouch"), robot.posture("extended")
    delta = (extended - crouch)[JOINTS_Q]
    s_grid = np.linspace(0.0, 1.0, LEG_SPEED_SAMPLES)
    h = 1e-6

    def at(s: float) -> np.ndarray:
        q = crouch.copy()
        q[JOINTS_Q] = crouch[JOINTS_Q] + s * delta
        return q

    lengths = np.array([leg_length_m(robot, at(s)) for s in s_grid])
    rates = np.array(
        [
            (leg_length_m(robot, at(s + h)) - leg_length_m(robot, at(s - h))) / (2 * h)
            for s in s_grid
        ]
    )
    if np.any(rates <= 0.0):
        s_bad = float(s_grid[int(np.argmax(rates <= 0.0))])
        raise ConfigError(
            f"robot '{robot.config.name}': the leg does not lengthen along the path from the "
            f"crouch to the extended posture (dr/ds <= 0 at s = {s_bad:.2f}); the extended "
            "posture must straighten the legs of the crouch, every joint moving one way"
        )
    torques = np.array([_foot_torque_per_force(robot, at(s)) for s in s_grid])  # (S, nu)
    degree = min(LEG_SPEED_FIT_DEGREE, LEG_SPEED_SAMPLES - 1)
    rho_poly = np.polyfit(lengths, rates, degree)
    errors = [float(np.max(np.abs(np.polyval(rho_poly, lengths) - rates)) / np.max(rates))]
    joints: list[LegJointSpeedLimit] = []
    seen: set[tuple[float, ...]] = set()
    for j in np.flatnonzero(np.abs(delta) > 1e-9):
        a_poly = np.polyfit(lengths, torques[:, j], degree)
        scale = max(float(np.max(torques[:, j])), 1e-12)
        errors.append(float(np.max(np.abs(np.polyval(a_poly, lengths) - torques[:, j]))) / scale)
        entry = LegJointSpeedLimit(
            name=robot.joint_names[j],
            path_rate_rad=float(abs(delta[j])),
            no_load_speed_rad_s=float(robot.limits.speed_rad_s[j]),
            peak_torque_nm=float(robot.limits.torque_nm[j]),
            torque_speed_knee=float(robot.limits.torque_speed_knee),
            torque_per_force_poly=tuple(float(c) for c in a_poly),
        )
        key = (
            round(entry.path_rate_rad, 9),
            entry.no_load_speed_rad_s,
            entry.peak_torque_nm,
            *(round(c, 9) for c in entry.torque_per_force_poly),
        )
        if key not in seen:  # the mirrored joint of the other leg adds nothing
            seen.add(key)
            joints.append(entry)
    return LegSpeedLimits(
        extension_rate_poly=tuple(float(c) for c in rho_poly),
        joints=tuple(joints),
        fit_error=max(errors),
    )


def sole_x_range_m(robot: Robot, posture: str = "crouch") -> tuple[float, float]:
    """Smallest and largest world x [m] of the sole corners at ``posture`` (feet flat)."""
    q = robot.posture(posture)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    xs = [
        float(data.oMf[fid].act(np.asarray(c, dtype=float))[0])
        for fid in robot.foot_frame_ids
        for c in robot.config.corners_in_foot_m
    ]
    return min(xs), max(xs)


def fslip_params_from_robot(robot: Robot) -> FslipParams:
    """F-SLIP parameters of a robot: mass, flywheel, leg range and force, arm limits, friction."""
    fq = fslip_quantities(robot)
    lower, upper = flywheel_angle_range_rad(robot)
    sign = swing_joint_sign(robot)
    idx = np.flatnonzero(robot.swing_mask)
    crouch = robot.posture("crouch")[JOINTS_Q]
    standing = robot.posture("standing")[JOINTS_Q]
    theta_crouch = float(sign * np.mean(crouch[idx] - standing[idx]))
    sole_min, sole_max = sole_x_range_m(robot)
    return FslipParams(
        mass_kg=fq.mass_kg,
        flywheel_inertia_kg_m2=fq.flywheel_inertia_kg_m2,
        flywheel_torque_limit_nm=fq.flywheel_torque_limit_nm,
        flywheel_rate_limit_rad_s=fq.flywheel_rate_limit_rad_s,
        flywheel_angle_lower_rad=lower,
        flywheel_angle_upper_rad=upper,
        flywheel_angle_crouch_rad=theta_crouch,
        leg_length_crouch_m=fq.leg_length_crouch_m,
        leg_length_extended_m=fq.leg_length_extended_m,
        leg_length_standing_m=fq.leg_length_standing_m,
        leg_angle_crouch_rad=leg_angle_rad(robot, robot.posture("crouch")),
        com_height_standing_m=fq.com_height_standing_m,
        sole_x_min_m=sole_min,
        sole_x_max_m=sole_max,
        leg_force_limit_n=leg_force_limit_n(robot),
        friction=robot.config.friction,
        leg_speed=leg_speed_limits(robot),
    )
