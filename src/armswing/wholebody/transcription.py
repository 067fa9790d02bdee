"""Direct transcription of the whole-body jump (trapezoidal, as the paper's eqs. 6-16).

Four phases, each of ``N_p`` intervals of ``dt_p = T_p / N_p`` (the durations ``T_p`` are
variables within bounds, the knot counts fixed):

====================  =====================================================================
``push_flat``         both soles flat: toe and heel on the ground, forces at both
``push_toe``          the heel may lift: the toe on the ground, the heel's force 0, heel z >= 0
``flight``            no force; toe and heel z >= 0
``landing``           both soles flat at the target distance; ends at rest
====================  =====================================================================

Variables: the state ``(q_k, v_k)`` at every knot (shared by the phases that meet there),
and per interval the joint torques ``tau`` (scaled by the peak torque) and the contact
forces ``f`` at the toe and heel (x, z; scaled by ``m g``; each the sum over the left and
right soles and their two corners), constant over the interval.

Rows (each a named block, :attr:`WholeBodyNlp.rows`, so that a test can read the one that
binds and its multiplier):

- trapezoidal kinematics ``q_{k+1} = q_k + dt/2 (v_k + v_{k+1})`` (the paper's rule, as
  in :mod:`armswing.fslip.transcription`) and the dynamics at the interval's midpoint,
  ``M(q_m) (v_{k+1} - v_k) = dt (B tau + J_toe^T f_toe + J_heel^T f_heel - h(q_m, v_m))``,
  for the base pitch and the joints; for the base x and z, the CoM's exact motion under
  the interval's constant forces (Newton's law, which the linear rows of the dynamics
  are): ``c_{k+1} = c_k + dt vc_k + dt^2/2 a_c``, ``vc_{k+1} = vc_k + dt a_c``,
  ``a_c = sum f / m + g``. So the CoM of the plan is the CoM the forces make, to the
  solver's tolerance, and the rest carries the midpoint rule's error. (A knot form, the
  dynamics at every knot with its own acceleration, has a rattling mode, knot velocities
  alternating about their mean, whose Coriolis terms the optimiser turns into work no
  joint does: docs/paper-notes.md.)
- contact: the toe (and heel) at their ground point at every knot of a contact phase
  (position rows only: with the trapezoidal rule, position *and* velocity rows at every
  knot would lock the rates along the curved contact manifold); at the touch-down knot
  also at rest (``J v = 0``), so the landing has no impact;
- unilateral forces ``f_z >= 0`` (bounds) and the friction cone eq. (10)
  ``|f_x| <= mu f_z`` as two linear rows per point. The CoP lies between heel and toe
  whenever both vertical forces are >= 0 (it is their force-weighted mean), so the CoP
  constraint of the sole is implied by the unilateral forces;
- each joint's torque-speed curve (:func:`torque_speed_rows`), linear in ``(w, tau)``, at
  both ends of each interval (the torque is constant over it);
- joint position limits (bounds), the joints' no-load speeds (bounds);
- NAS: the arm joints held at their start angles (rows ``arm held``);
- the pitch bound (:attr:`WholeBodySettings.pitch_bound_rad`): the base's (a variable
  bound) and, where a trunk joint turns the torso frame against the base, the torso
  frame's (rows at every knot, :meth:`SagittalModel.torso_pitch_rad`);
- the take-off: ``vz >= 0``; the apex ``z_to + vz^2 / 2g`` (eq. 6-7's ballistic flight)
  is the objective (a) or equals ``z_stand + h`` (b, c);
- the landing: soles flat at ``x_start + d``, final ``v = 0``, the CoM at its standing
  height, and a static equilibrium of the last knot within the limits (eqs. 14-16).

Objectives (:class:`Objective`): (a) ``apex``: the highest apex; (b) ``work``: the least
positive joint work ``sum_i s_i`` with slacks ``s >= 0, s >= tau_i dq_i`` (a constant torque's
exact work over the interval); (c)
``energy``: the paper's eq. (11), ``sum (c1 rdd^2 + c2 tau_swing^2) dt`` over the stance
intervals (at their midpoints), ``r`` the CoM's distance to the soles' midpoint (taken at
rest: ``rdd`` from the CoM's velocity and its acceleration ``sum f / m + g``). A small torque regularisation
``eps sum (tau / tau_peak)^2 dt`` makes the optimum unique.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from armswing.fslip.transcription import IPOPT_WARM_START
from armswing.wholebody.interval import interval_function
from armswing.wholebody.model import N_BASE, SagittalModel
from armswing.wholebody.rows import (
    CONTACTS,
    PHASES,
    Objective,
    Row,
    WholeBodySettings,
    control_change_rows,
    phase_contacts,
    torque_speed_rows,
)

__all__ = [
    "CONTACTS",
    "PHASES",
    "NlpSolution",
    "Objective",
    "Row",
    "WholeBodyNlp",
    "WholeBodySettings",
    "torque_speed_rows",
]

INF = math.inf
# The program's variables are SX symbols: the model's SX functions called on them are
# inlined, so the program is one SX expression whose derivatives CasADi builds over it
# (``cold_build_s`` of benchmarks/bench_wholebody.py, 5-7 s) and evaluates in its SX virtual
# machine; the Hessian of the Lagrangian is most of a solve (0.59 s of a 1.0 s warm solve
# of Purple's jump, 37 evaluations).
SYM = ca.SX
FORCE_BOUND = 20.0  # box bound on each contact force component [m g] (far from active)
# IPOPT ends that count as solved when the rows are then met (checked by the caller).
ACCEPTED_STATUS = (
    "Solved_To_Acceptable_Level",
    "Search_Direction_Becomes_Too_Small",
    "Error_In_Step_Computation",  # a stalled step at a point whose rows are met
)


@dataclass
class NlpSolution:
    """One solve's primal values (physical units), cost, status and multipliers."""

    w: np.ndarray
    g: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    cost: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    max_violation: float
    worst: str
    raw: dict[str, np.ndarray] = field(default_factory=dict)


class WholeBodyNlp:
    """The transcribed program for one model, settings, objective and arm mode.

    Parameters ``p = (h, d)``: target height (unused by the apex objective) and distance.
    """

    def __init__(
        self,
        model: SagittalModel,
        q_start: np.ndarray,
        settings: WholeBodySettings,
        objective: Objective,
        arm_swing: bool,
    ) -> None:
        self.model, self.settings, self.objective, self.arm_swing = (
            model,
            settings,
            objective,
            arm_swing,
        )
        nq, nj = model.nq, len(model.joints)
        self.nq, self.nj = nq, nj
        self.q_start = np.asarray(q_start, dtype=float)
        mg = model.mass_kg * model.gravity_m_s2
        self.weight_n = mg
        g0 = model.gravity_m_s2
        peaks = np.array([j.peak_torque_nm for j in model.joints])
        no_load = np.array([j.no_load_speed_rad_s for j in model.joints])
        knee = model.robot.limits.torque_speed_knee
        span = np.maximum(no_load * (1.0 - knee), 1e-12)
        mu = settings.friction if settings.friction is not None else model.robot.config.friction
        self.friction = float(mu)
        self.contacts = phase_contacts(settings.heel_lift)
        self.intervals = tuple(settings.intervals)
        self.starts = tuple(int(sum(self.intervals[:p])) for p in range(len(PHASES)))
        self.n_knots = int(sum(self.intervals)) + 1

        syms: list[Any] = []
        self.index: dict[str, slice] = {}

        def var(name: str, n: int) -> Any:
            s = SYM.sym(name, n)
            start = sum(int(x.numel()) for x in syms)
            syms.append(s)
            self.index[name] = slice(start, start + n)
            return s

        T = var("T", len(PHASES))
        Q = [var(f"q{k}", nq) for k in range(self.n_knots)]
        V = [var(f"v{k}", nq) for k in range(self.n_knots)]
        U: dict[tuple[int, int], Any] = {}
        Fc: dict[tuple[int, int, str], Any] = {}
        S: dict[tuple[int, int], Any] = {}
        for p, phase in enumerate(PHASES):
            for i in range(self.intervals[p]):
                U[p, i] = var(f"u_{phase}_{i}", nj)
                for c in self.contacts[phase]:
                    Fc[p, i, c] = var(f"f_{c}_{phase}_{i}", 2)
                if objective is Objective.WORK:
                    S[p, i] = var(f"s_{phase}_{i}", nj)
        # The final rest: torques and forces that hold the last knot (eq. 16's static end).
        U[3, -1] = var("u_hold", nj)
        for c in self.contacts["landing"]:
            Fc[3, -1, c] = var(f"f_{c}_hold", 2)
        w = ca.vertcat(*syms)
        self.n_w = int(w.numel())
        par = SYM.sym("p", 2)
        h_target, d_target = par[0], par[1]

        toe0 = np.array(model.toe_fn(self.q_start)).ravel()
        heel0 = np.array(model.heel_fn(self.q_start)).ravel()
        self.toe_start_m, self.heel_start_m = toe0, heel0
        self.com_standing_z_m = float(np.array(model.com_fn(model.q_standing)).ravel()[1])
        ground = {
            (0, "toe"): ca.DM([toe0[0], 0.0]),
            (0, "heel"): ca.DM([heel0[0], 0.0]),
            (1, "toe"): ca.DM([toe0[0], 0.0]),
            (1, "heel"): ca.DM([heel0[0], 0.0]),
            (3, "toe"): ca.vertcat(toe0[0] + d_target, 0.0),
            (3, "heel"): ca.vertcat(heel0[0] + d_target, 0.0),
        }
        qs, vs = ca.SX.sym("q", nq), ca.SX.sym("v", nq)
        toe_j, heel_j = model.toe_jacobian_fn(qs), model.heel_jacobian_fn(qs)
        com_vel = model.centroidal_fn(qs, vs)[0:2] / model.mass_kg
        self._com_vel_fn = ca.Function("com_vel", [qs, vs], [com_vel])
        # Eq. (11)'s leg: from the soles' midpoint (at rest in stance) to the CoM,
        # r = |c - p|, rdd = e . a_c + (|vc|^2 - (e . vc)^2) / r with e = (c - p) / r.
        vc_s, ac_s = ca.SX.sym("vc", 2), ca.SX.sym("ac", 2)
        leg = model.com_fn(qs) - 0.5 * (model.toe_fn(qs) + model.heel_fn(qs))
        r = ca.norm_2(leg)
        e = leg / r
        rdd = ca.dot(e, ac_s) + (ca.dot(vc_s, vc_s) - ca.dot(e, vc_s) ** 2) / r
        rdd_fn = ca.Function("rdd", [qs, vc_s, ac_s], [rdd])
        jac = {"toe": toe_j, "heel": heel_j}
        jac_fn = {c: ca.Function(f"J{c}", [qs], [jac[c]]) for c in jac}
        pos_fn = {"toe": model.toe_fn, "heel": model.heel_fn}
        B = ca.DM(model.actuation())
        swing = np.array([model.robot.swing_mask[j.joint_index] for j in model.joints])

        g_rows: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []
        rows: list[Row] = []

        def add(
            exprs: list[Any] | Any, lo: float, hi: float, label: str, p: int | None, k: int | None
        ) -> None:
            e = ca.vertcat(*exprs) if isinstance(exprs, list) else exprs
            start = len(lbg)
            g_rows.append(e)
            n = int(e.numel())
            lbg.extend([lo] * n)
            ubg.extend([hi] * n)
            rows.append(Row(label, None if p is None else PHASES[p], k, start, start + n))

        cost: Any = 0
        eps = settings.torque_regularization
        arms = [N_BASE + j for j in range(nj) if model.joints[j].is_arm]
        # The joints whose torque changes are bounded: all but NAS's held arms (whose
        # torques follow the body's motion; the controller holds them by their own rule).
        moving = [j for j in range(nj) if arm_swing or not model.joints[j].is_arm]

        def friction_rows(p: int, i: int) -> None:
            """Friction rows of the contact forces of interval i (or the hold, -1)."""
            for c in self.contacts[PHASES[p]]:
                fx, fz = Fc[p, i, c][0], Fc[p, i, c][1]
                add(mu * fz - fx, 0.0, INF, f"friction cone {c} fx <= mu fz (eq. 10)", p, i)
                add(mu * fz + fx, 0.0, INF, f"friction cone {c} -mu fz <= fx (eq. 10)", p, i)
            contacts = self.contacts[PHASES[p]]
            if settings.min_normal_force_fraction > 0.0 and contacts and i >= 0:  # in m g
                fz_total = ca.sum1(ca.vertcat(*[Fc[p, i, c][1] for c in contacts]))
                add(fz_total, settings.min_normal_force_fraction, INF, "soles pressed", p, i)

        interval_fn = {
            phase: interval_function(
                model, self._com_vel_fn, self.contacts[phase], B, peaks, mg, g0
            )
            for phase in PHASES
        }

        def torque_rows(p: int, i: int, tau: Any, v: Any, where: str) -> None:
            for j in range(nj):
                for expr, label in torque_speed_rows(
                    v[N_BASE + j],
                    tau[j],
                    float(peaks[j]),
                    float(no_load[j]),
                    float(span[j]),
                    settings.braking_full_torque,
                    settings.torque_fraction,
                ):
                    add(expr, 0.0, INF, f"{label} {model.joints[j].name} {where}", p, i)

        for p, phase in enumerate(PHASES):
            n_int = self.intervals[p]
            dt = T[p] / n_int
            for i in range(n_int + 1):  # knot rows
                k = self.starts[p] + i
                q, v = Q[k], V[k]
                # Contact rows; the first knot of a phase continuing a contact is the last
                # of the previous phase (its rows are there already).
                for c in self.contacts[phase]:
                    shared = i == 0 and p > 0 and c in self.contacts[PHASES[p - 1]]
                    # The heel's z at the last knot follows from the others: the sole's
                    # angle is linear in q, the touch-down and final knots at rest.
                    implied = c == "heel" and k == self.n_knots - 1
                    if k > 0 and not shared and not implied:
                        # The toe's x and z and the heel's z fix a flat sole (the heel's x
                        # would repeat the sole's length: a dependent row).
                        rows_of = slice(0, 2) if c == "toe" else slice(1, 2)
                        add(
                            (pos_fn[c](q) - ground[(p, c)])[rows_of],
                            0.0,
                            0.0,
                            f"{c} on the ground",
                            p,
                            i,
                        )
                        if i == 0:  # touch-down: the foot arrives at rest (no impact)
                            add((jac_fn[c](q) @ v)[rows_of], 0.0, 0.0, f"{c} at rest", p, i)
                if phase == "push_toe" and i > 0 and "heel" not in self.contacts[phase]:
                    add(pos_fn["heel"](q)[1], 0.0, INF, "heel above the ground", p, i)
                if phase == "flight" and 0 < i < n_int:
                    add(pos_fn["toe"](q)[1], 0.0, INF, "toe above the ground in flight", p, i)
                    add(pos_fn["heel"](q)[1], 0.0, INF, "heel above the ground in flight", p, i)
                if not arm_swing and arms and i > 0:  # knot 0 of a phase: held already
                    add(
                        ca.vertcat(*[q[c] - self.q_start[c] for c in arms]),
                        0.0,
                        0.0,
                        "arm held (NAS)",
                        p,
                        i,
                    )
            # The equality rows of all the phase's intervals: one mapped call.
            k0 = self.starts[p]
            outs = interval_fn[phase].map(n_int)(
                ca.horzcat(*Q[k0 : k0 + n_int]),
                ca.horzcat(*V[k0 : k0 + n_int]),
                ca.horzcat(*Q[k0 + 1 : k0 + n_int + 1]),
                ca.horzcat(*V[k0 + 1 : k0 + n_int + 1]),
                ca.horzcat(*[U[p, i] for i in range(n_int)]),
                *[ca.horzcat(*[Fc[p, i, c] for i in range(n_int)]) for c in self.contacts[phase]],
                ca.repmat(dt, 1, n_int),
            )
            labels = (
                "trapezoidal q (pitch, joints)",
                "dynamics M dv = dt (B tau + J^T f - h) at the midpoint",
                "CoM position under constant forces",
                "CoM velocity under constant forces",
            )
            for i in range(n_int):
                for out, label in zip(outs, labels, strict=True):
                    add(out[:, i], 0.0, 0.0, label, p, i)
            for i in range(n_int):  # interval rows
                k = self.starts[p] + i
                dq, dv = Q[k + 1] - Q[k], V[k + 1] - V[k]
                q_mid = 0.5 * (Q[k] + Q[k + 1])
                tau = peaks * U[p, i]
                friction_rows(p, i)
                torque_rows(p, i, tau, V[k], "at the interval start")
                torque_rows(p, i, tau, V[k + 1], "at the interval end")
                if nj:
                    cost += eps * ca.sumsqr(U[p, i]) * dt
                # The controls' changes to the next interval of the same contacts.
                nxt = (p, i + 1) if i + 1 < n_int else (p + 1, 0)
                same = nxt[0] < len(PHASES) and (
                    nxt[0] == p or self.contacts[PHASES[nxt[0]]] == self.contacts[phase]
                )
                contacts = self.contacts[phase]
                for expr, lo, hi, label in control_change_rows(
                    settings,
                    [Fc[p, i, c] for c in contacts],
                    [Fc[(*nxt, c)] for c in contacts] if same else None,
                    U[p, i][moving] if moving else None,
                    U[nxt][moving] if same and moving else None,
                    p == 0 and i == 0,
                    contacts,
                ):
                    add(expr, lo, hi, label, p, i)
                if settings.rate_regularization > 0.0 and same:
                    change = ca.sumsqr(U[nxt] - U[p, i]) if nj else 0
                    for c in self.contacts[phase]:
                        change += ca.sumsqr(Fc[(*nxt, c)] - Fc[p, i, c])
                    cost += settings.rate_regularization * change
                cost += settings.acceleration_regularization * ca.sumsqr(dv) / dt
                if objective is Objective.WORK:
                    # Work of a constant torque over the interval: tau dq (exact).
                    work = tau * dq[N_BASE:]
                    add(S[p, i] - work, 0.0, INF, "positive work slack s >= tau dq", p, i)
                    cost += ca.sum1(S[p, i])
                if objective is Objective.ENERGY and self.contacts[phase]:
                    tau_swing = ca.vertcat(*[tau[j] for j in range(nj) if swing[j]])
                    f_total = sum((Fc[p, i, c] for c in self.contacts[phase]), ca.DM.zeros(2))
                    acc_com = g0 * f_total + ca.DM([0.0, -g0])
                    vc_mid = 0.5 * (
                        self._com_vel_fn(Q[k], V[k]) + self._com_vel_fn(Q[k + 1], V[k + 1])
                    )
                    rdd_i = rdd_fn(q_mid, vc_mid, acc_com)
                    cost += (settings.c1 * rdd_i**2 + settings.c2 * ca.sumsqr(tau_swing)) * dt
        # The torso frame's pitch within the bound, where a joint turns it against the base
        # (the bound of the base's pitch is a variable bound, :meth:`bounds`).
        bound = settings.pitch_bound_rad
        if model.torso_body != 0 and bound < math.pi / 2:
            for k in range(1, self.n_knots):
                add(
                    model.torso_pitch_rad(Q[k]),
                    -bound,
                    bound,
                    "torso frame pitch within the bound",
                    None,
                    k,
                )
        # The final rest: static equilibrium of the last knot within the limits.
        q_end = Q[-1]
        zero = ca.DM.zeros(nq)
        tau_hold = peaks * U[3, -1]
        friction_rows(3, -1)
        rhs = B @ tau_hold
        for c in self.contacts["landing"]:
            rhs = rhs + jac_fn[c](q_end).T @ (mg * Fc[3, -1, c])
        add(
            (model.inverse_dynamics(q_end, zero, zero) - rhs) / mg,
            0.0,
            0.0,
            "final rest: static equilibrium (eq. 16)",
            3,
            None,
        )
        k_to = self.starts[2]
        com_to = model.com_fn(Q[k_to])
        vel_to = self._com_vel_fn(Q[k_to], V[k_to])
        apex = com_to[1] + vel_to[1] ** 2 / (2.0 * g0) - self.com_standing_z_m
        self._apex_fn = ca.Function("apex", [w], [apex])
        add(vel_to[1], 0.0, INF, "take-off vz >= 0", None, None)
        if objective is Objective.APEX:
            cost += -settings.apex_weight * apex
        else:
            add(apex - h_target, 0.0, 0.0, "apex z_to + vz^2/2g = z_stand + h", None, None)
        add(
            model.com_fn(Q[-1])[1] - self.com_standing_z_m,
            0.0,
            0.0,
            "final CoM at its standing height (eq. 14)",
            None,
            None,
        )
        if settings.rest_over_soles:
            add(
                model.com_fn(Q[-1])[0] - (0.5 * (toe0[0] + heel0[0]) + d_target),
                0.0,
                0.0,
                "final CoM above the soles' midpoint",
                None,
                None,
            )
        self.rows = tuple(rows)
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        g_all = ca.vertcat(*g_rows)
        self._nlp = {"x": w, "p": par, "f": cost, "g": g_all}
        self._g_fn = ca.Function("g", [w, par], [g_all])
        self._solvers: dict[bool, Any] = {}
        self.peaks, self.no_load, self.span = peaks, no_load, span

    # ---------------------------------------------------------------- layout
    def block(self, w: np.ndarray, name: str) -> np.ndarray:
        return np.asarray(w[self.index[name]])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Variable bounds: start state fixed, joint ranges and no-load speeds, torques
        within peak, f_z >= 0, durations, landing at rest."""
        lbx, ubx = np.full(self.n_w, -INF), np.full(self.n_w, INF)
        lo_j, hi_j = self.joint_bounds_rad()
        pitch = self.settings.pitch_bound_rad
        lo_q = np.concatenate([[-INF, 0.0, -pitch], lo_j])
        hi_q = np.concatenate([[INF, INF, pitch], hi_j])
        hi_v = np.concatenate([[20.0, 20.0, 50.0], self.no_load])
        for k in range(self.n_knots):
            lbx[self.index[f"q{k}"]], ubx[self.index[f"q{k}"]] = lo_q, hi_q
            lbx[self.index[f"v{k}"]], ubx[self.index[f"v{k}"]] = -hi_v, hi_v
        lbx[self.index["q0"]] = ubx[self.index["q0"]] = self.q_start
        lbx[self.index["v0"]] = ubx[self.index["v0"]] = 0.0
        last = f"v{self.n_knots - 1}"
        lbx[self.index[last]] = ubx[self.index[last]] = 0.0
        if self.settings.rest_over_soles:  # and upright: the landing's torso-level task
            pitch_end = self.index[f"q{self.n_knots - 1}"].start + N_BASE - 1
            lbx[pitch_end] = ubx[pitch_end] = 0.0
        for p, phase in enumerate(PHASES):
            lbx[self.index["T"].start + p], ubx[self.index["T"].start + p] = (
                self.settings.duration_bounds_s[p]
            )
            for i in range(self.intervals[p]):
                lbx[self.index[f"u_{phase}_{i}"]] = -1.0
                ubx[self.index[f"u_{phase}_{i}"]] = 1.0
                for c in self.contacts[phase]:
                    sl = self.index[f"f_{c}_{phase}_{i}"]
                    lbx[sl] = [-FORCE_BOUND, 0.0]
                    ubx[sl] = [FORCE_BOUND, FORCE_BOUND]
                if self.objective is Objective.WORK:
                    lbx[self.index[f"s_{phase}_{i}"]] = 0.0
        lbx[self.index["u_hold"]], ubx[self.index["u_hold"]] = -1.0, 1.0
        for c in self.contacts["landing"]:
            sl = self.index[f"f_{c}_hold"]
            lbx[sl] = [-FORCE_BOUND, 0.0]
            ubx[sl] = [FORCE_BOUND, FORCE_BOUND]
        return lbx, ubx

    def joint_bounds_rad(self) -> tuple[np.ndarray, np.ndarray]:
        """The planned joint ranges (nj,) each: the joint's range less
        ``joint_limit_margin_rad`` at both ends, a knee at least ``knee_bend_min_rad``
        from straight; each range contains the start angle (else it is left there)."""
        s = self.settings
        lo, hi = [], []
        for c, j in enumerate(self.model.joints):
            a, b = j.lower_rad + s.joint_limit_margin_rad, j.upper_rad - s.joint_limit_margin_rad
            if "knee" in j.name and s.knee_bend_min_rad > 0.0:
                if j.standing_rad >= 0.0:
                    a = max(a, s.knee_bend_min_rad)
                else:
                    b = min(b, -s.knee_bend_min_rad)
            q0 = float(self.q_start[N_BASE + c])
            lo.append(min(a, q0))
            hi.append(max(b, q0))
        return np.array(lo), np.array(hi)

    def apex_m(self, w: np.ndarray) -> float:
        return float(self._apex_fn(w))

    def row_values(self, w: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.asarray(self._g_fn(w, p)).ravel()

    def find_rows(self, label: str, phase: str | None = None) -> list[Row]:
        """The row blocks whose label starts with ``label`` (in ``phase`` if given)."""
        return [
            r
            for r in self.rows
            if r.label.startswith(label) and (phase is None or r.phase == phase)
        ]

    # ---------------------------------------------------------------- solve
    def solver(self, warm: bool) -> Any:
        if warm not in self._solvers:
            opts: dict[str, Any] = {
                "print_time": False,
                "ipopt.print_level": 0,
                "ipopt.sb": "yes",
                "ipopt.linear_solver": "mumps",
                "ipopt.tol": self.settings.ipopt_tol,
                "ipopt.constr_viol_tol": self.settings.ipopt_constr_viol_tol,
                "ipopt.max_iter": self.settings.ipopt_max_iter,
                "ipopt.hessian_approximation": "exact",
                "ipopt.mu_strategy": "adaptive",
            }
            if warm:
                opts.update({**IPOPT_WARM_START, "ipopt.mu_init": 1e-5})
            self._solvers[warm] = ca.nlpsol("wholebody", "ipopt", self._nlp, opts)
        return self._solvers[warm]

    def solve(
        self, w0: np.ndarray, p: np.ndarray, warm: dict[str, np.ndarray] | None = None
    ) -> NlpSolution:
        """Solve from the guess ``w0`` or warm from a previous solution's ``raw`` vectors."""
        lbx, ubx = self.bounds()
        args: dict[str, Any] = {
            "x0": np.clip(w0, lbx, ubx),
            "lbx": lbx,
            "ubx": ubx,
            "lbg": self.lbg,
            "ubg": self.ubg,
            "p": p,
        }
        use_warm = warm is not None and len(warm.get("w", ())) == self.n_w
        if use_warm and warm is not None:
            args.update(x0=np.clip(warm["w"], lbx, ubx), lam_x0=warm["lam_x"], lam_g0=warm["lam_g"])
        solver = self.solver(use_warm)
        start = time.perf_counter()
        sol = solver(**args)
        elapsed = time.perf_counter() - start
        stats = solver.stats()
        x = np.clip(np.asarray(sol["x"]).ravel(), lbx, ubx)
        g = self.row_values(x, p)
        viol = np.maximum(self.lbg - g, 0.0) + np.maximum(g - self.ubg, 0.0)
        worst_i = int(np.argmax(viol)) if len(viol) else 0
        worst = next((r for r in self.rows if r.start <= worst_i < r.stop), None)
        worst_text = (
            f"'{worst.label}'"
            + (f" in {worst.phase}" if worst.phase else "")
            + (f" at knot {worst.knot}" if worst.knot is not None else "")
            if worst
            else ""
        )
        lam_g = np.asarray(sol["lam_g"]).ravel()
        lam_x = np.asarray(sol["lam_x"]).ravel()
        return NlpSolution(
            w=x,
            g=g,
            lam_g=lam_g,
            lam_x=lam_x,
            cost=float(sol["f"]),
            status=str(stats.get("return_status", "unknown")),
            success=bool(stats.get("success", False))
            or str(stats.get("return_status")) in ACCEPTED_STATUS,
            iterations=int(stats.get("iter_count", -1)),
            solve_time_s=elapsed,
            max_violation=float(viol.max()) if len(viol) else 0.0,
            worst=worst_text,
            raw={"w": x, "lam_x": lam_x, "lam_g": lam_g},
        )
