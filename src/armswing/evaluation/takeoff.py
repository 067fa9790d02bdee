"""What arm swing changed at take-off, from a closed-loop log (issue 24, item 3).

The same budget as a whole-body plan's (:mod:`armswing.wholebody.decomposition`), measured
on the simulated jump, over its push-off (the first ``jumping`` tick to the first
``flight`` tick):

- the apex above standing, ``h = (z_to - z_stand) + vz_to^2 / 2g``: the CoM height at
  take-off and the height the take-off speed buys;
- the work-energy theorem, ``KE_to - KE_0 = W_legs+trunk + W_arms + W_gravity + W_rest``:
  ``KE = v^T M(q) v / 2`` the whole body's kinetic energy at the push-off's start and at
  take-off; ``W`` the joints' work ``int sum_i tau_i qd_i dt`` (the applied torques, the
  trapezoidal rule over the 1 kHz log); ``W_gravity = -m g (z_to - z_0)``; ``W_rest``
  (``work_residual_j``) what is left: the soft contacts' and the joints' damping work, and
  the integration of the log;
- the arms' linear momentum at take-off, the sum of their bodies' ``m_b v_b`` (x, z), and
  their share of the CoM's vertical momentum ``m vz_com``.

The log holds the base pose, the joints' positions and velocities, the CoM velocity and the
centroidal angular momentum, not the base's twist: :func:`full_velocity` recovers it from
``h_G = A_G(q) v`` (eq. (17)'s centroidal map), whose base block is the locked body's
spatial inertia, invertible. Everything else is a pure function of arrays.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from armswing.evaluation.tables import Table
from armswing.experiment.run_log import Run
from armswing.fslip.model import GRAVITY_M_S2
from armswing.robot.info import BASE_NV, BASE_Q, JOINTS_Q, JOINTS_V
from armswing.robot.robot import Robot, load_robot
from armswing.wholebody.decomposition import TakeoffBudget, arm_swing_difference

__all__ = [
    "TakeoffBudget",
    "apex_split_m",
    "arm_swing_difference",
    "full_velocity",
    "group_work_j",
    "push_off_window",
    "robot_of_run",
    "state_at",
    "takeoff_budget_of_run",
    "takeoff_document",
    "takeoff_table",
]


def push_off_window(phase: np.ndarray) -> tuple[int, int] | None:
    """(first ``jumping`` row, first ``flight`` row) of a log's phase column; None if the
    run never pushed off or never took off."""
    jumping = np.flatnonzero(phase == "jumping")
    flight = np.flatnonzero(phase == "flight")
    if jumping.size == 0 or flight.size == 0 or flight[0] <= jumping[0]:
        return None
    return int(jumping[0]), int(flight[0])


def apex_split_m(
    z_takeoff_m: float, vz_takeoff_m_s: float, z_standing_m: float, gravity_m_s2: float
) -> tuple[float, float, float]:
    """(apex above standing, take-off height above standing, height bought by the speed)
    of a ballistic flight: ``h = (z_to - z_stand) + vz_to^2 / 2g`` [m]."""
    height = z_takeoff_m - z_standing_m
    speed = vz_takeoff_m_s**2 / (2.0 * gravity_m_s2) if vz_takeoff_m_s > 0.0 else 0.0
    return height + speed, height, speed


def group_work_j(
    time_s: np.ndarray, tau_nm: np.ndarray, qd_rad_s: np.ndarray, columns: np.ndarray
) -> float:
    """``int sum_{i in columns} tau_i qd_i dt`` [J] by the trapezoidal rule; ``tau_nm`` and
    ``qd_rad_s`` are (n, nu), ``columns`` a boolean (nu,) mask."""
    power = np.sum(tau_nm[:, columns] * qd_rad_s[:, columns], axis=1)
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(time_s)))


def full_velocity(
    robot: Robot,
    q: np.ndarray,
    joint_velocity_rad_s: np.ndarray,
    com_velocity_m_s: np.ndarray,
    angular_momentum_n_m_s: np.ndarray,
) -> np.ndarray:
    """The generalized velocity ``v`` (Pinocchio's, the base twist in the base frame) with
    the given joint velocities, CoM velocity and centroidal angular momentum (world axes):
    the solution of ``A_G(q)[:, :6] v_base = h_G - A_G(q)[:, 6:] qd``."""
    model, data = robot.model, robot.data
    centroidal_map = pin.computeCentroidalMap(model, data, q)
    h = np.concatenate([robot.mass_kg * com_velocity_m_s, angular_momentum_n_m_s])
    rhs = h - centroidal_map[:, JOINTS_V] @ joint_velocity_rad_s
    v = np.zeros(robot.nv)
    v[:BASE_NV] = np.linalg.solve(centroidal_map[:, :BASE_NV], rhs)
    v[JOINTS_V] = joint_velocity_rad_s
    return v


def _joint_block(run: Run, prefix: str, suffix: str, names: Sequence[str]) -> np.ndarray:
    return np.column_stack([np.asarray(run.columns[f"{prefix}{n}{suffix}"]) for n in names])


def state_at(run: Run, robot: Robot, row: int) -> tuple[np.ndarray, np.ndarray]:
    """``(q, v)`` of the logged row ``row``, in Pinocchio's layout (:func:`full_velocity`)."""
    c = run.columns
    base = [c[k][row] for k in ("base_x_m", "base_y_m", "base_z_m")]
    quaternion = [c[k][row] for k in ("base_qx", "base_qy", "base_qz", "base_qw")]
    q = np.zeros(robot.nq)
    q[BASE_Q] = np.array(base + quaternion, dtype=float)
    q[JOINTS_Q] = [c[f"q_{n}_rad"][row] for n in robot.joint_names]
    qd = np.array([c[f"qd_{n}_rad_s"][row] for n in robot.joint_names], dtype=float)
    com_v = np.array([c[f"com_v{a}_m_per_s"][row] for a in "xyz"], dtype=float)
    angular = np.array(
        [c["hg_roll_n_m_s"][row], c["hg_pitch_n_m_s"][row], c["hg_yaw_n_m_s"][row]], dtype=float
    )
    return q, full_velocity(robot, q, qd, com_v, angular)


def kinetic_energy_j(robot: Robot, q: np.ndarray, v: np.ndarray) -> float:
    """``v^T M(q) v / 2`` [J]."""
    return float(pin.computeKineticEnergy(robot.model, robot.data, q, v))


def arm_momentum_kg_m_s(robot: Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The arms' linear momentum in the world [kg m/s]: each arm's subtree (the bodies
    below the first arm joint of its chain), ``m_subtree v_com,subtree``."""
    model, data = robot.model, robot.data
    pin.centerOfMass(model, data, q, v)
    arm_joint_ids = [model.getJointId(n) for n in robot.config.arm_joints]
    roots = [j for j in arm_joint_ids if model.parents[j] not in arm_joint_ids]
    return np.sum([data.mass[j] * np.array(data.vcom[j]) for j in roots], axis=0)


def robot_of_run(run: Run) -> Robot:
    """The robot a run was made with: its config's robot (a built-in name or a path) at
    the config's arm mass scale."""
    config = run.metadata.get("config", {})
    name = config.get("robot") or run.metadata.get("robot_config")
    return load_robot(name, arm_mass_scale=float(config.get("arm_mass_scale", 1)))


def takeoff_budget_of_run(
    run: Run, robot: Robot, gravity_m_s2: float = GRAVITY_M_S2
) -> TakeoffBudget | None:
    """The take-off budget of a simulated jump (module doc); None if it never took off."""
    c = run.columns
    window = push_off_window(np.asarray(c["phase"]))
    if window is None:
        return None
    start, takeoff = window
    time_s = np.asarray(c["time_s"])[start : takeoff + 1]
    rows = slice(start, takeoff + 1)
    names = robot.joint_names
    tau = _joint_block(run, "tau_", "_nm", names)[rows]
    qd = _joint_block(run, "qd_", "_rad_s", names)[rows]
    arms = robot.arm_mask
    q0, v0 = state_at(run, robot, start)
    q_to, v_to = state_at(run, robot, takeoff)
    z0, z_to = float(c["com_z_m"][start]), float(c["com_z_m"][takeoff])
    vz_to = float(c["com_vz_m_per_s"][takeoff])
    z_stand = float(run.metadata["com_height_standing_m"])
    apex, height, speed = apex_split_m(z_to, vz_to, z_stand, gravity_m_s2)
    ke0, ke_to = kinetic_energy_j(robot, q0, v0), kinetic_energy_j(robot, q_to, v_to)
    w_arms = group_work_j(time_s, tau, qd, arms)
    w_legs = group_work_j(time_s, tau, qd, ~arms)
    w_gravity = -robot.mass_kg * gravity_m_s2 * (z_to - z0)
    arm_p = arm_momentum_kg_m_s(robot, q_to, v_to)
    total_z = robot.mass_kg * vz_to
    return TakeoffBudget(
        apex_m=apex,
        takeoff_height_m=height,
        speed_height_m=speed,
        takeoff_kinetic_energy_j=ke_to,
        work_legs_trunk_j=w_legs,
        work_arms_j=w_arms,
        work_gravity_j=w_gravity,
        work_residual_j=ke_to - ke0 - (w_legs + w_arms + w_gravity),
        arms_momentum_x_kg_m_s=float(arm_p[0]),
        arms_momentum_z_kg_m_s=float(arm_p[2]),
        arms_momentum_share_z=float(arm_p[2] / total_z) if abs(total_z) > 1e-12 else 0.0,
    )


def takeoff_document(runs: Mapping[str, Run]) -> dict[str, dict[str, Any]]:
    """``{"AS": budget, "NAS": budget, "difference": AS - NAS}`` of a pair, as plain dicts;
    a scenario that never took off (or whose log is not of its robot) is left out, and so is
    the difference, and ``reasons`` says why."""
    budgets = {}
    reasons = {}
    for scenario, run in runs.items():
        robot = robot_of_run(run)
        if set(run.joint_names) != set(robot.joint_names):
            reasons[scenario] = f"the log's joints are not those of the robot '{robot.config.name}'"
            continue
        budget = takeoff_budget_of_run(run, robot)
        if budget is None:
            reasons[scenario] = "no push-off and take-off in the log"
        else:
            budgets[scenario] = budget
    doc: dict[str, dict[str, Any]] = {s: dataclasses.asdict(b) for s, b in budgets.items()}
    if reasons:
        doc["reasons"] = reasons
    if "AS" in budgets and "NAS" in budgets:
        doc["difference"] = arm_swing_difference(budgets["AS"], budgets["NAS"])
    return doc


def _number(value: object) -> float:
    return float(value) if isinstance(value, int | float) else float("nan")


_ROWS: tuple[tuple[str, str], ...] = (
    ("apex_m", "apex above standing [m]"),
    ("takeoff_height_m", "  CoM height at take-off, above standing [m]"),
    ("speed_height_m", "  vz^2 / 2g at take-off [m]"),
    ("takeoff_kinetic_energy_j", "kinetic energy at take-off [J]"),
    ("work_legs_trunk_j", "  work of the legs and trunk over the push-off [J]"),
    ("work_arms_j", "  work of the arms over the push-off [J]"),
    ("work_gravity_j", "  work of gravity over the push-off [J]"),
    ("work_residual_j", "  the rest (contacts, damping, the log's integration) [J]"),
    ("arms_momentum_z_kg_m_s", "arms' vertical momentum at take-off [kg m/s]"),
    ("arms_momentum_share_z", "  share of the CoM's vertical momentum"),
    ("arms_momentum_x_kg_m_s", "arms' forward momentum at take-off [kg m/s]"),
)


_WORK_ROWS: tuple[tuple[str, str], ...] = (
    ("energy_legs_trunk_j", "joint work |tau qd| over the jump, legs and trunk [J]"),
    ("energy_arms_j", "joint work |tau qd| over the jump, arms [J]"),
    ("energy_total_j", "joint work |tau qd| over the jump, all joints [J]"),
)


def takeoff_table(
    doc: Mapping[str, Mapping[str, Any]],
    work: Mapping[str, Mapping[str, object]] | None = None,
    profile: str = "",
) -> Table:
    """The take-off budget of a pair, AS, NAS and AS - NAS per term (:func:`takeoff_document`),
    then, from ``work`` (each scenario's metrics values), the joint work over the whole jump
    split between legs and trunk and arms (what the legs save against what the arms spend);
    a scenario that never took off shows ``n/a``."""
    nan = float("nan")
    rows: list[tuple[str, float, float, float]] = [
        (
            label,
            doc.get("AS", {}).get(key, nan),
            doc.get("NAS", {}).get(key, nan),
            doc.get("difference", {}).get(key, nan),
        )
        for key, label in _ROWS
    ]
    for key, label in _WORK_ROWS if work else ():
        a, b = (_number((work or {}).get(s, {}).get(key)) for s in ("AS", "NAS"))
        rows.append((label, a, b, a - b))
    suffix = f" [controller: {profile}]" if profile else ""
    return Table(
        key=f"takeoff_budget_{profile}" if profile else "takeoff_budget",
        title=f"What arm swing changed at take-off{suffix}",
        columns=("term", "AS", "NAS", "AS - NAS"),
        rows=tuple(rows),
        notes=(
            "Over the push-off (the first jumping tick to take-off): apex = take-off height "
            "+ vz^2 / 2g; kinetic energy gained = joints' work + gravity's + the rest. The "
            "arms' momentum is their bodies' (carried by the trunk as well as swung).",
        ),
    )
