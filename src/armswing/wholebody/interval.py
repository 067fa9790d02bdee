"""The whole-body program's rows of one interval (:mod:`armswing.wholebody.transcription`):
trapezoidal kinematics, midpoint dynamics and the CoM under the interval's constant forces,
as one CasADi SX function per contact set."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from armswing.wholebody.model import N_BASE, SagittalModel

NOMINAL_DT_S = 0.03  # scale of the dynamics rows (of the order of the knot spacing)


def interval_function(
    model: SagittalModel,
    com_vel_fn: Any,
    contacts: tuple[str, ...],
    B: Any,
    peaks: np.ndarray,
    mg: float,
    g0: float,
) -> Any:
    """One interval's equality rows as an SX function (called once per interval):
    trapezoidal q (pitch, joints), midpoint dynamics (pitch, joints), CoM position and
    velocity under the constant forces.

    Args:
        model: The sagittal model.
        com_vel_fn: ``(q, v) -> (2,)`` the CoM's velocity (x, z) [m/s].
        contacts: The interval's contact points (``toe``, ``heel``), their forces in m g.
        B: (nq, nj) the actuation matrix; ``peaks`` (nj,) the peak torques the controls
            ``u`` are scaled by [N m].
        mg: The robot's weight [N]; ``g0`` gravity [m/s^2].
    """
    nq, nj = model.nq, len(model.joints)
    q0, v0, q1, v1 = (ca.SX.sym(n, nq) for n in ("q0", "v0", "q1", "v1"))
    u = ca.SX.sym("u", nj)
    forces = [ca.SX.sym(f"f_{c}", 2) for c in contacts]
    dt = ca.SX.sym("dt")
    q_mid, v_mid, dv = 0.5 * (q0 + q1), 0.5 * (v0 + v1), v1 - v0
    jac = {"toe": model.toe_jacobian_fn, "heel": model.heel_jacobian_fn}
    rhs = B @ (peaks * u)
    f_total: Any = ca.DM.zeros(2)
    for c, f in zip(contacts, forces, strict=True):
        rhs = rhs + jac[c](q_mid).T @ (mg * f)
        f_total = f_total + f
    # dt ID(q_m, v_m, dv / dt) = M(q_m) dv + dt h(q_m, v_m) (dt > 0: the durations'
    # lower bounds are > 0).
    dyn = dt * (model.inverse_dynamics(q_mid, v_mid, dv / dt) - rhs) / (mg * NOMINAL_DT_S)
    trap = (q1 - q0 - 0.5 * dt * (v0 + v1))[N_BASE - 1 :]
    # The CoM under the interval's constant forces, exactly (Newton's law, the linear
    # rows of the dynamics): these replace the base x, z rows.
    acc_com = g0 * f_total + ca.DM([0.0, -g0])
    vc0, vc1 = com_vel_fn(q0, v0), com_vel_fn(q1, v1)
    com_pos = model.com_fn(q1) - model.com_fn(q0) - dt * vc0 - 0.5 * dt**2 * acc_com
    com_v = vc1 - vc0 - dt * acc_com
    return ca.Function(
        f"interval_{'_'.join(contacts) or 'flight'}",
        [q0, v0, q1, v1, u, *forces, dt],
        [trap, dyn[N_BASE - 1 :], com_pos, com_v],
    )


__all__ = ["NOMINAL_DT_S", "interval_function"]
