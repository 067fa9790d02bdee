"""Re-integration of a plan through the planar dynamics, with its torques and forces.

``M(q) qdd = B tau + J_toe^T f_toe + J_heel^T f_heel - h(q, qd)``, the torques and forces
constant over each interval as in the program, integrated by an adaptive Runge-Kutta
method (:func:`scipy.integrate.solve_ivp`) from the plan's first knot. The CoM of the
result, against the plan's CoM at its knots, measures the transcription's error.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from armswing.wholebody.model import SagittalModel
from armswing.wholebody.plan import PHASE_NAMES, WholeBodyPlan


def forward_dynamics_function(model: SagittalModel) -> ca.Function:
    """``qdd(q, v, tau, f_toe, f_heel)`` of the planar model (CasADi, SX): M from the
    inverse dynamics' Jacobian in ``a`` (exact, ID is linear in ``a``)."""
    nq, nj = model.nq, len(model.joints)
    q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
    tau, f_toe, f_heel = ca.SX.sym("tau", nj), ca.SX.sym("f_toe", 2), ca.SX.sym("f_heel", 2)
    zero = ca.DM.zeros(nq)
    mass = ca.jacobian(model.inverse_dynamics(q, zero, a), a)
    force = ca.DM(model.actuation()) @ tau - model.inverse_dynamics(q, v, zero)
    force += model.toe_jacobian_fn(q).T @ f_toe + model.heel_jacobian_fn(q).T @ f_heel
    return ca.Function("qdd", [q, v, tau, f_toe, f_heel], [ca.solve(mass, force)])


def reintegrated_com_m(
    model: SagittalModel, plan: WholeBodyPlan, phases: tuple[str, ...] = ("push_flat", "push_toe")
) -> tuple[np.ndarray, np.ndarray]:
    """The CoM (x, z) [m] at the knots of ``phases`` (which must start at t = 0 and follow
    each other): re-integrated (n, 2), and as planned (n, 2)."""
    wanted = {PHASE_NAMES.index(p) for p in phases}
    intervals = [j for j in range(len(plan.interval_phase)) if plan.interval_phase[j] in wanted]
    qdd = forward_dynamics_function(model)
    nq = model.nq
    x = np.concatenate([plan.q[0], plan.v[0]])
    out = [np.array(model.com_fn(plan.q[0])).ravel()]
    for j in intervals:
        tau, f_toe, f_heel = plan.tau_nm[j], plan.toe_force_n[j], plan.heel_force_n[j]

        def rhs(_t: float, y: np.ndarray, tau=tau, f_toe=f_toe, f_heel=f_heel) -> np.ndarray:
            acc = np.array(qdd(y[:nq], y[nq:], tau, f_toe, f_heel)).ravel()
            return np.concatenate([y[nq:], acc])

        t0, t1 = float(plan.time_s[j]), float(plan.time_s[j + 1])
        if t1 > t0:
            sol = solve_ivp(rhs, (t0, t1), x, rtol=1e-10, atol=1e-12)
            x = sol.y[:, -1]
        out.append(np.array(model.com_fn(x[:nq])).ravel())
    knots = [0, *[j + 1 for j in intervals]]
    return np.array(out), plan.com_position_in_world_m[knots]
