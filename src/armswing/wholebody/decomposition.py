"""What arm swing buys: the take-off budget of a plan and the AS - NAS difference.

For one plan (issue 24, item 3), over the push-off (t = 0 at rest to the take-off):

- the apex above standing splits as ``h = (z_to - z_stand) + vz_to^2 / 2g``: the CoM
  height at take-off and the height the take-off speed buys (ballistic flight);
- the work-energy theorem, ``KE_to - KE_0 = W_legs+trunk + W_arms + W_gravity``, with
  ``KE = v^T M v / 2`` the whole body's kinetic energy (``KE_0 = 0``, the start at rest),
  ``W`` the joints' work ``sum_i tau_i dq_i`` (exact for the program's constant torques),
  ``W_gravity = -m g (z_to - z_0)``; the stance contacts do no work (the soles' points do
  not move); ``work_residual_j`` is what the discretisation leaves of the balance;
- the arms' momentum at take-off, ``sum_{arm bodies} m_b v_b`` (x, z), and their share of
  the CoM's vertical momentum ``m vz_com`` (the horizontal one can be near 0).

:func:`arm_swing_difference` subtracts two budgets term by term (AS minus NAS), and
:func:`joint_work_split` splits a plan's positive joint work between legs+trunk and arms
(at a fixed target: what the legs save against what the arms spend).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from armswing.wholebody.model import N_BASE, SagittalModel
from armswing.wholebody.plan import PHASE_NAMES, WholeBodyPlan


@dataclass(frozen=True)
class TakeoffBudget:
    """The take-off of one plan, in the terms of the module doc (SI units)."""

    apex_m: float
    takeoff_height_m: float
    speed_height_m: float
    takeoff_kinetic_energy_j: float
    work_legs_trunk_j: float
    work_arms_j: float
    work_gravity_j: float
    work_residual_j: float
    arms_momentum_x_kg_m_s: float
    arms_momentum_z_kg_m_s: float
    arms_momentum_share_z: float


def _push_off_intervals(plan: WholeBodyPlan) -> np.ndarray:
    push = {PHASE_NAMES.index("push_flat"), PHASE_NAMES.index("push_toe")}
    return np.flatnonzero(np.isin(plan.interval_phase, list(push)))


def takeoff_budget(model: SagittalModel, plan: WholeBodyPlan) -> TakeoffBudget:
    """The take-off budget of ``plan`` (module doc)."""
    intervals = _push_off_intervals(plan)
    k_to = int(intervals[-1]) + 1
    q, v = plan.q[k_to], plan.v[k_to]
    g = model.gravity_m_s2
    z_stand = float(np.array(model.com_fn(model.q_standing)).ravel()[1])
    z_to, vz_to = plan.com_position_in_world_m[k_to, 1], plan.com_velocity_in_world_m_s[k_to, 1]
    z_0 = plan.com_position_in_world_m[0, 1]
    ke = 0.5 * float(v @ model.mass_matrix(q) @ v)
    work = plan.tau_nm[intervals] * np.diff(plan.q, axis=0)[intervals][:, N_BASE:]
    arms = model.arm_mask()
    w_arms = float(work[:, arms].sum())
    w_legs = float(work[:, ~arms].sum())
    w_gravity = -model.mass_kg * g * (z_to - z_0)
    momentum = np.array(model.body_momentum_fn(q, v))  # (2, n_bodies)
    arm_bodies = model.arm_body_mask()
    total = momentum.sum(axis=1)
    arm = momentum[:, arm_bodies].sum(axis=1)
    share_z = float(arm[1] / total[1]) if abs(total[1]) > 1e-12 else 0.0
    return TakeoffBudget(
        apex_m=float(z_to + vz_to**2 / (2 * g) - z_stand),
        takeoff_height_m=float(z_to - z_stand),
        speed_height_m=float(vz_to**2 / (2 * g)),
        takeoff_kinetic_energy_j=ke,
        work_legs_trunk_j=w_legs,
        work_arms_j=w_arms,
        work_gravity_j=float(w_gravity),
        work_residual_j=float(ke - (w_legs + w_arms + w_gravity)),
        arms_momentum_x_kg_m_s=float(arm[0]),
        arms_momentum_z_kg_m_s=float(arm[1]),
        arms_momentum_share_z=share_z,
    )


def arm_swing_difference(with_arms: TakeoffBudget, without: TakeoffBudget) -> dict[str, float]:
    """Each term of two budgets, AS minus NAS (``apex_m`` is the sum of the two height
    terms' differences; ``takeoff_kinetic_energy_j`` that of the three works' and the
    residual's)."""
    a, b = dataclasses.asdict(with_arms), dataclasses.asdict(without)
    return {k: float(a[k] - b[k]) for k in a}


def joint_work_split(model: SagittalModel, plan: WholeBodyPlan) -> dict[str, float]:
    """Positive joint work [J] of the whole plan: legs+trunk, arms, and in total."""
    work = plan.tau_nm * np.diff(plan.q, axis=0)[:, N_BASE:]
    positive = np.maximum(work, 0.0)
    arms = model.arm_mask()
    return {
        "positive_work_legs_trunk_j": float(positive[:, ~arms].sum()),
        "positive_work_arms_j": float(positive[:, arms].sum()),
        "positive_work_j": float(positive.sum()),
    }
