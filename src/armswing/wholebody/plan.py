"""The :class:`WholeBodyPlan`: the optimum of the whole-body program, sampled at any time.

Time runs from the onset of the push-off (t = 0, crouched rest) through the heel lift,
take-off, touchdown and the final rest. Positions are in the world frame of the planar
model (x forward, z up, ground at z = 0, the start soles' midpoint at x = 0). Coordinates
are the planar ones of :class:`armswing.wholebody.model.SagittalModel`: ``q = (x, z,
pitch, q_1 .. q_n)`` (base origin, base pitch, the merged joints: left angle, the right
joint alike), torques and forces are the sums over the two sides.

Knots and intervals: the states ``q``, ``v`` are at the knots (a knot shared by two phases
once); the torques and contact forces are constant over each interval (the program's
controls), with the acceleration ``a = (v_{k+1} - v_k) / dt``. Between the knots ``v`` is
linear and ``q`` quadratic, ``q(t) = q_k + v_k s + a s^2 / 2``, which is exactly the
trapezoidal rule of the program (for the base x and z, which the program moves by the
CoM's rows instead, the small remainder to the next knot is added linearly). The CoM is interpolated as the trapezoidal rule implies
from its knot velocities, ``c(t) = c_k + vc_k s + (vc_{k+1} - vc_k) s^2 / (2 dt)``, its
velocity linearly (an approximation within the discretisation error); the centroidal
momentum and the sole points linearly. After the landing the plan holds its last knot
with the hold torques and forces (:attr:`WholeBodyPlan.hold_tau_nm`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

PHASE_NAMES = ("push_flat", "push_toe", "flight", "landing")


@dataclass(frozen=True)
class WholeBodySample:
    """The plan at one time (world frame, SI units).

    Attributes:
        t_s: Time [s]; phase: its phase name.
        q, v, a: Planar coordinates, rates, accelerations (nq,).
        tau_nm: Merged joint torques (nj,) [N m].
        toe_force_n, heel_force_n: Ground forces (x, z) at the toe and heel [N].
        com_position_in_world_m, com_velocity_in_world_m_s: (2,) CoM.
        centroidal_momentum: (3,) ``(m xd, m zd, L_y)`` [kg m/s, kg m^2/s], about the CoM.
        toe_position_in_world_m, heel_position_in_world_m: (2,) sole points [m].
    """

    t_s: float
    phase: str
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau_nm: np.ndarray
    toe_force_n: np.ndarray
    heel_force_n: np.ndarray
    com_position_in_world_m: np.ndarray
    com_velocity_in_world_m_s: np.ndarray
    centroidal_momentum: np.ndarray
    toe_position_in_world_m: np.ndarray
    heel_position_in_world_m: np.ndarray


@dataclass(frozen=True)
class WholeBodyPlan:
    """A whole-body jump plan (:func:`armswing.wholebody.planner.WholeBodyPlanner.plan`).

    Attributes:
        robot: Robot config name.
        arm_swing: AS (every joint free) or NAS (arm joints held).
        objective: ``apex``, ``work`` or ``energy``.
        height_m: The target apex above standing (None for the apex objective).
        distance_m: The target distance (soles' travel) [m].
        apex_m: The apex ``z_to + vz^2 / 2g`` above the standing CoM height [m].
        coordinate_names: The planar coordinates (nq,).
        joint_names: The merged joints (nj,) (left names).
        phase_durations_s: (4,) durations of :data:`PHASE_NAMES`.
        time_s: (K,) knot times; q, v: (K, nq) knot states.
        interval_phase: (K-1,) the phase index of each interval.
        a: (K-1, nq) accelerations; tau_nm: (K-1, nj) torques; toe_force_n,
            heel_force_n: (K-1, 2) ground forces, constant over each interval.
        hold_tau_nm, hold_toe_force_n, hold_heel_force_n: what holds the final rest.
        com_position_in_world_m, com_velocity_in_world_m_s: (K, 2) at the knots;
            com_acceleration_in_world_m_s2: (K-1, 2), ``sum f / m + g`` per interval;
            centroidal_momentum: (K, 3); toe_position_in_world_m,
            heel_position_in_world_m: (K, 2).
        cost: Objective value.
        positive_work_j, absolute_work_j: ``int max(tau qd, 0) dt`` and ``int |tau qd| dt``
            over all joints and the whole plan (trapezoidal) [J].
        solver: ``iterations``, ``solve_time_s``, ``status``, ``knots``, ``variables``.
        warm_start: The solver's vectors (``w``, ``lam_x``, ``lam_g``) to restart from.
    """

    robot: str
    arm_swing: bool
    objective: str
    height_m: float | None
    distance_m: float
    apex_m: float
    coordinate_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    phase_durations_s: np.ndarray
    time_s: np.ndarray
    interval_phase: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau_nm: np.ndarray
    toe_force_n: np.ndarray
    heel_force_n: np.ndarray
    hold_tau_nm: np.ndarray
    hold_toe_force_n: np.ndarray
    hold_heel_force_n: np.ndarray
    com_position_in_world_m: np.ndarray
    com_velocity_in_world_m_s: np.ndarray
    com_acceleration_in_world_m_s2: np.ndarray
    centroidal_momentum: np.ndarray
    toe_position_in_world_m: np.ndarray
    heel_position_in_world_m: np.ndarray
    cost: float
    positive_work_j: float
    absolute_work_j: float
    solver: dict[str, Any] = field(default_factory=dict)
    warm_start: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    # ---------------------------------------------------------------- times
    @property
    def takeoff_s(self) -> float:
        return float(np.sum(self.phase_durations_s[:2]))

    @property
    def heel_off_s(self) -> float:
        return float(self.phase_durations_s[0])

    @property
    def touchdown_s(self) -> float:
        return float(np.sum(self.phase_durations_s[:3]))

    @property
    def duration_s(self) -> float:
        return float(np.sum(self.phase_durations_s))

    def phase_at(self, t_s: float) -> str:
        """Phase name at ``t_s``: phases are [start, end), the last one closed."""
        ends = np.cumsum(self.phase_durations_s)
        for name, end in zip(PHASE_NAMES, ends, strict=True):
            if t_s < end:
                return name
        return PHASE_NAMES[-1]

    def knots_of(self, phase: str) -> np.ndarray:
        """Indices of the knots of one phase (both ends included)."""
        sel = np.flatnonzero(self.interval_phase == PHASE_NAMES.index(phase))
        return np.append(sel, sel[-1] + 1)

    # ---------------------------------------------------------------- sampling
    def sample(self, t_s: float) -> WholeBodySample:
        """The plan at time ``t_s`` [s], clipped to ``[0, duration_s]`` (the module doc
        says how it interpolates)."""
        t = float(np.clip(t_s, 0.0, self.duration_s))
        n = len(self.time_s) - 1
        j = int(np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, n - 1))
        # A zero-length interval (a phase at a duration bound of 0) is skipped.
        while j < n - 1 and self.time_s[j + 1] <= self.time_s[j]:
            j += 1
        h = float(self.time_s[j + 1] - self.time_s[j])
        s = t - float(self.time_s[j])
        a = self.a[j]
        at_end = t >= self.duration_s
        vc0, vc1 = self.com_velocity_in_world_m_s[j], self.com_velocity_in_world_m_s[j + 1]
        frac = s / h if h > 0.0 else 0.0

        def lin(y: np.ndarray) -> np.ndarray:
            return np.asarray(y[j] + (y[j + 1] - y[j]) * frac)

        # The base x, z follow the CoM rows, not the trapezoidal rule: what the quadratic
        # leaves of the next knot is closed linearly (0 for the trapezoidal coordinates).
        closing = self.q[j + 1] - (self.q[j] + 0.5 * h * (self.v[j] + self.v[j + 1]))
        hold = (self.hold_tau_nm, self.hold_toe_force_n, self.hold_heel_force_n)
        tau, toe_f, heel_f = (
            hold if at_end else (self.tau_nm[j], self.toe_force_n[j], self.heel_force_n[j])
        )
        return WholeBodySample(
            t_s=t,
            phase=self.phase_at(t),
            q=self.q[j] + self.v[j] * s + 0.5 * a * s * s + closing * frac,
            v=self.v[j] + a * s,
            a=np.zeros_like(a) if at_end else a.copy(),
            tau_nm=np.array(tau),
            toe_force_n=np.array(toe_f),
            heel_force_n=np.array(heel_f),
            com_position_in_world_m=self.com_position_in_world_m[j]
            + vc0 * s
            + (vc1 - vc0) * s * s / (2.0 * h if h > 0.0 else 1.0),
            com_velocity_in_world_m_s=lin(self.com_velocity_in_world_m_s),
            centroidal_momentum=lin(self.centroidal_momentum),
            toe_position_in_world_m=lin(self.toe_position_in_world_m),
            heel_position_in_world_m=lin(self.heel_position_in_world_m),
        )

    def summary(self) -> dict[str, Any]:
        """The plan's headline numbers (JSON-ready)."""
        return {
            "robot": self.robot,
            "arm_swing": self.arm_swing,
            "objective": self.objective,
            "height_m": self.height_m,
            "distance_m": self.distance_m,
            "apex_m": self.apex_m,
            "phase_durations_s": [float(x) for x in self.phase_durations_s],
            "positive_work_j": self.positive_work_j,
            "absolute_work_j": self.absolute_work_j,
            "cost": self.cost,
            "solver": dict(self.solver),
        }


def joint_work_j(tau_nm: np.ndarray, dq_rad: np.ndarray) -> tuple[float, float]:
    """Positive and absolute joint work [J] of torques constant over intervals:
    ``sum_i sum_j max(tau_ij dq_ij, 0)`` and ``sum_i sum_j |tau_ij dq_ij|``, with ``dq``
    the joints' travel over each interval, (n_intervals, nj) both."""
    work = np.asarray(tau_nm) * np.asarray(dq_rad)
    return float(np.maximum(work, 0.0).sum()), float(np.abs(work).sum())
