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
and per phase and knot the acceleration ``a``, the joint torques ``tau`` (scaled by the
peak torque) and the contact forces ``f`` at the toe and heel (x, z; scaled by ``m g``;
each is the sum over the left and right soles and their two corners).

Rows (each a named block, :attr:`WholeBodyNlp.rows`, so that a test can read the one that
binds and its multiplier):

- dynamics ``ID(q, v, a) = B tau + J_toe^T f_toe + J_heel^T f_heel`` at each knot;
- trapezoidal integration ``q_{k+1} = q_k + dt/2 (v_k + v_{k+1})``, the same for ``v``
  from ``a``;
- contact: the toe (and heel) at their ground point at every knot of a contact phase
  (position rows only: with the trapezoidal rule, position *and* velocity rows at every
  knot would lock the rates along the curved contact manifold); at the touch-down knot
  also at rest (``J v = 0``), so the landing has no impact;
- unilateral forces ``f_z >= 0`` (bounds) and the friction cone eq. (10)
  ``|f_x| <= mu f_z`` as two linear rows per point. The CoP lies between heel and toe
  whenever both vertical forces are >= 0 (it is their force-weighted mean), so the CoP
  constraint of the sole is implied by the unilateral forces;
- each joint's torque-speed curve (:func:`torque_speed_rows`), linear in ``(w, tau)``;
- joint position limits (bounds), the joints' no-load speeds (bounds);
- NAS: the arm joints held at their start angles (rows ``arm held``);
- the take-off: ``vz >= 0``; the apex ``z_to + vz^2 / 2g`` (eq. 6-7's ballistic flight)
  is the objective (a) or equals ``z_stand + h`` (b, c);
- the landing: soles flat at ``x_start + d``, final ``v = a = 0`` and the CoM at its
  standing height (eqs. 14-16).

Objectives (:class:`Objective`): (a) ``apex``: the highest apex; (b) ``work``: the least
positive joint work ``sum_k w_k s_k dt`` with slacks ``s >= 0, s >= tau qd``; (c)
``energy``: the paper's eq. (11), ``sum (c1 rdd^2 + c2 tau_swing^2) dt`` over the stance
knots, ``r`` the CoM's distance to the sole midpoint. A small torque regularisation
``eps sum (tau / tau_peak)^2 dt`` makes the optimum unique.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import casadi as ca
import numpy as np

from armswing.wholebody.model import N_BASE, SagittalModel

INF = math.inf
PHASES = ("push_flat", "push_toe", "flight", "landing")
CONTACTS: dict[str, tuple[str, ...]] = {
    "push_flat": ("toe", "heel"),
    "push_toe": ("toe",),
    "flight": (),
    "landing": ("toe", "heel"),
}


class Objective(Enum):
    APEX = "apex"
    WORK = "work"
    ENERGY = "energy"


@dataclass(frozen=True)
class WholeBodySettings:
    """Settings of the whole-body program.

    Attributes:
        intervals: Intervals per phase (push_flat, push_toe, flight, landing).
        duration_bounds_s: (lower, upper) duration of each phase [s].
        torque_regularization: ``eps`` on ``sum (tau / tau_peak)^2 dt`` [1/s].
        acceleration_regularization: ``eps_a`` on ``sum |a|^2 dt``: damps the trapezoidal
            rule's rattling mode (knot velocities alternating about their mean).
        c1, c2: Weights of eq. (11) (the F-SLIP planner's defaults).
        ipopt_tol, ipopt_constr_viol_tol, ipopt_max_iter: IPOPT options.
        constraint_check_tol: Largest row violation accepted as feasible.
        braking_full_torque: The actuator model's braking rule
            (:class:`armswing.robot.actuator.ActuatorConfig`).
    """

    intervals: tuple[int, int, int, int] = (12, 4, 10, 10)
    duration_bounds_s: tuple[tuple[float, float], ...] = (
        (0.1, 0.8),
        (0.0, 0.15),
        (0.05, 1.0),
        (0.15, 0.8),
    )
    torque_regularization: float = 1e-3
    acceleration_regularization: float = 1e-5
    c1: float = 1.0
    c2: float = 5.0e-4
    ipopt_tol: float = 1e-6
    ipopt_constr_viol_tol: float = 1e-8
    ipopt_max_iter: int = 1000
    constraint_check_tol: float = 1e-6
    braking_full_torque: bool = True
    friction: float | None = None
    """Friction coefficient of the cone (None: the robot config's)."""


@dataclass(frozen=True)
class Row:
    """One block of rows of g: what it stands for, its phase and knot (None: global)."""

    label: str
    phase: str | None
    knot: int | None
    start: int
    stop: int


def torque_speed_rows(
    w: Any, tau: Any, peak: float, no_load: float, span: float, braking_full_torque: bool
) -> list[tuple[Any, str]]:
    """The torque-speed curve of :class:`armswing.robot.actuator.ActuatorModel` as linear
    rows ``>= 0`` in ``(w, tau)`` (exact; no ``abs``):

    ``|tau| <= P min(1, (w0 - |w|) / span)`` when braking is limited too, is the hexagon
    ``P -+ tau >= 0``, ``P (w0 -+ w) / span -+ tau >= 0`` (both signs of each);
    with full braking torque only the driving side falls: ``P -+ tau >= 0``,
    ``P (w0 - w) / span - tau >= 0``, ``P (w0 + w) / span + tau >= 0``.
    Rows are divided by ``P`` (O(1)).
    """
    rows = [
        (1.0 - tau / peak, "torque <= peak"),
        (1.0 + tau / peak, "torque >= -peak"),
        ((no_load - w) / span - tau / peak, "torque-speed curve, driving forward"),
        ((no_load + w) / span + tau / peak, "torque-speed curve, driving backward"),
    ]
    if not braking_full_torque:
        rows += [
            ((no_load + w) / span - tau / peak, "torque-speed curve, braking backward"),
            ((no_load - w) / span + tau / peak, "torque-speed curve, braking forward"),
        ]
    return rows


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
        self.intervals = tuple(settings.intervals)
        self.starts = tuple(int(sum(self.intervals[:p])) for p in range(len(PHASES)))
        self.n_knots = int(sum(self.intervals)) + 1

        syms: list[Any] = []
        self.index: dict[str, slice] = {}

        def var(name: str, n: int) -> Any:
            s = ca.SX.sym(name, n)
            start = sum(int(x.numel()) for x in syms)
            syms.append(s)
            self.index[name] = slice(start, start + n)
            return s

        T = var("T", len(PHASES))
        Q = [var(f"q{k}", nq) for k in range(self.n_knots)]
        V = [var(f"v{k}", nq) for k in range(self.n_knots)]
        A: dict[tuple[int, int], Any] = {}
        U: dict[tuple[int, int], Any] = {}
        Fc: dict[tuple[int, int, str], Any] = {}
        S: dict[tuple[int, int], Any] = {}
        for p, phase in enumerate(PHASES):
            for i in range(self.intervals[p] + 1):
                A[p, i] = var(f"a_{phase}_{i}", nq)
                U[p, i] = var(f"u_{phase}_{i}", nj)
                for c in CONTACTS[phase]:
                    Fc[p, i, c] = var(f"f_{c}_{phase}_{i}", 2)
                if objective is Objective.WORK:
                    S[p, i] = var(f"s_{phase}_{i}", nj)
        w = ca.vertcat(*syms)
        self.n_w = int(w.numel())
        par = ca.SX.sym("p", 2)
        h_target, d_target = par[0], par[1]

        toe0 = np.array(model.toe_fn(self.q_start)).ravel()
        heel0 = np.array(model.heel_fn(self.q_start)).ravel()
        self.toe_start_m, self.heel_start_m = toe0, heel0
        self.com_standing_z_m = float(np.array(model.com_fn(model.q_standing)).ravel()[1])
        ground = {
            (0, "toe"): ca.DM([toe0[0], 0.0]),
            (0, "heel"): ca.DM([heel0[0], 0.0]),
            (1, "toe"): ca.DM([toe0[0], 0.0]),
            (3, "toe"): ca.vertcat(toe0[0] + d_target, 0.0),
            (3, "heel"): ca.vertcat(heel0[0] + d_target, 0.0),
        }
        qs, vs, as_ = ca.SX.sym("q", nq), ca.SX.sym("v", nq), ca.SX.sym("a", nq)
        toe_j, heel_j = model.toe_jacobian_fn(qs), model.heel_jacobian_fn(qs)
        com_vel = model.centroidal_fn(qs, vs)[0:2] / model.mass_kg
        self._com_vel_fn = ca.Function("com_vel", [qs, vs], [com_vel])
        sole_mid = 0.5 * (model.toe_fn(qs) + model.heel_fn(qs))
        r = ca.norm_2(model.com_fn(qs) - sole_mid)
        rd = ca.jacobian(r, qs) @ vs
        rdd = ca.jacobian(rd, qs) @ vs + ca.jacobian(rd, vs) @ as_
        rdd_fn = ca.Function("rdd", [qs, vs, as_], [rdd])
        jac = {"toe": toe_j, "heel": heel_j}
        jac_fn = {c: ca.Function(f"J{c}", [qs], [jac[c]]) for c in jac}
        pos_fn = {"toe": model.toe_fn, "heel": model.heel_fn}
        B = ca.DM(model.actuation())
        swing = np.array([model.robot.swing_mask[j.joint_index] for j in model.joints])

        g_rows: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []
        rows: list[Row] = []

        def add(exprs: list[Any] | Any, lo: float, hi: float, label: str, p: int | None, k: int | None) -> None:
            e = ca.vertcat(*exprs) if isinstance(exprs, list) else exprs
            start = len(lbg)
            g_rows.append(e)
            n = int(e.numel())
            lbg.extend([lo] * n)
            ubg.extend([hi] * n)
            rows.append(Row(label, None if p is None else PHASES[p], k, start, start + n))

        cost: Any = 0
        eps = settings.torque_regularization
        for p, phase in enumerate(PHASES):
            n_int = self.intervals[p]
            dt = T[p] / n_int
            for i in range(n_int + 1):
                k = self.starts[p] + i
                q, v, a = Q[k], V[k], A[p, i]
                tau = peaks * U[p, i] if nj else ca.SX.zeros(0)
                weight = dt * (0.5 if i in (0, n_int) else 1.0)  # trapezoidal quadrature
                rhs = B @ tau
                for c in CONTACTS[phase]:
                    rhs += jac_fn[c](q).T @ (mg * Fc[p, i, c])
                add(
                    (model.inverse_dynamics(q, v, a) - rhs) / mg,
                    0.0,
                    0.0,
                    "dynamics ID(q, v, a) = B tau + J^T f",
                    p,
                    i,
                )
                first_fixed = k == 0
                # Contact rows; the first knot of a phase continuing a contact is the last
                # of the previous phase (its rows are there already).
                for c in CONTACTS[phase]:
                    shared = i == 0 and p > 0 and c in CONTACTS[PHASES[p - 1]]
                    # The heel's z at the last knot follows from the others: the sole's
                    # angle is linear in q, the touch-down and final knots at rest.
                    implied = c == "heel" and k == self.n_knots - 1
                    if not first_fixed and not shared and not implied:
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
                    fx, fz = Fc[p, i, c][0], Fc[p, i, c][1]
                    add(mu * fz - fx, 0.0, INF, f"friction cone {c} fx <= mu fz (eq. 10)", p, i)
                    add(mu * fz + fx, 0.0, INF, f"friction cone {c} -mu fz <= fx (eq. 10)", p, i)
                if phase == "push_toe" and i > 0:
                    add(pos_fn["heel"](q)[1], 0.0, INF, "heel above the ground", p, i)
                if phase == "flight" and 0 < i < n_int:
                    add(pos_fn["toe"](q)[1], 0.0, INF, "toe above the ground in flight", p, i)
                    add(pos_fn["heel"](q)[1], 0.0, INF, "heel above the ground in flight", p, i)
                for j in range(nj):
                    for expr, label in torque_speed_rows(
                        v[N_BASE + j],
                        tau[j],
                        float(peaks[j]),
                        float(no_load[j]),
                        float(span[j]),
                        settings.braking_full_torque,
                    ):
                        add(expr, 0.0, INF, f"{label} {model.joints[j].name}", p, i)
                arms = [N_BASE + j for j in range(nj) if model.joints[j].is_arm]
                if not arm_swing and arms and i > 0:  # knot 0 of a phase: held already
                        add(
                            ca.vertcat(*[q[c] - self.q_start[c] for c in arms]),
                            0.0,
                            0.0,
                            "arm held (NAS)",
                            p,
                            i,
                        )
                if nj:
                    cost += eps * ca.sumsqr(U[p, i]) * weight
                cost += settings.acceleration_regularization * ca.sumsqr(a) * weight
                if objective is Objective.WORK:
                    power = tau * v[N_BASE:]
                    add(S[p, i] - power, 0.0, INF, "positive power slack s >= tau qd", p, i)
                    cost += ca.sum1(S[p, i]) * weight
                if objective is Objective.ENERGY and CONTACTS[phase]:
                    tau_swing = ca.vertcat(*[tau[j] for j in range(nj) if swing[j]])
                    rdd_k = rdd_fn(q, v, a)
                    cost += (settings.c1 * rdd_k**2 + settings.c2 * ca.sumsqr(tau_swing)) * weight
            for i in range(n_int):
                k = self.starts[p] + i
                add(
                    Q[k + 1] - Q[k] - 0.5 * dt * (V[k] + V[k + 1]),
                    0.0,
                    0.0,
                    "trapezoidal q",
                    p,
                    i,
                )
                add(
                    V[k + 1] - V[k] - 0.5 * dt * (A[p, i] + A[p, i + 1]),
                    0.0,
                    0.0,
                    "trapezoidal v",
                    p,
                    i,
                )
        k_to = self.starts[2]
        com_to = model.com_fn(Q[k_to])
        vel_to = self._com_vel_fn(Q[k_to], V[k_to])
        apex = com_to[1] + vel_to[1] ** 2 / (2.0 * g0) - self.com_standing_z_m
        self._apex_fn = ca.Function("apex", [w], [apex])
        add(vel_to[1], 0.0, INF, "take-off vz >= 0", None, None)
        if objective is Objective.APEX:
            cost += -apex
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
        model, nq = self.model, self.nq
        lbx, ubx = np.full(self.n_w, -INF), np.full(self.n_w, INF)
        lo_q = np.concatenate([[-INF, 0.0, -math.pi / 2], [j.lower_rad for j in model.joints]])
        hi_q = np.concatenate([[INF, INF, math.pi / 2], [j.upper_rad for j in model.joints]])
        hi_v = np.concatenate([[20.0, 20.0, 50.0], self.no_load])
        for k in range(self.n_knots):
            lbx[self.index[f"q{k}"]], ubx[self.index[f"q{k}"]] = lo_q, hi_q
            lbx[self.index[f"v{k}"]], ubx[self.index[f"v{k}"]] = -hi_v, hi_v
        lbx[self.index["q0"]] = ubx[self.index["q0"]] = self.q_start
        lbx[self.index["v0"]] = ubx[self.index["v0"]] = 0.0
        last = f"v{self.n_knots - 1}"
        lbx[self.index[last]] = ubx[self.index[last]] = 0.0
        for p, phase in enumerate(PHASES):
            lbx[self.index["T"].start + p], ubx[self.index["T"].start + p] = (
                self.settings.duration_bounds_s[p]
            )
            for i in range(self.intervals[p] + 1):
                lbx[self.index[f"u_{phase}_{i}"]] = -1.0
                ubx[self.index[f"u_{phase}_{i}"]] = 1.0
                lbx[self.index[f"a_{phase}_{i}"]] = -500.0
                ubx[self.index[f"a_{phase}_{i}"]] = 500.0
                for c in CONTACTS[phase]:
                    sl = self.index[f"f_{c}_{phase}_{i}"]
                    lbx[sl] = [-10.0, 0.0]
                    ubx[sl] = [10.0, 10.0]
                if self.objective is Objective.WORK:
                    lbx[self.index[f"s_{phase}_{i}"]] = 0.0
        end = f"a_landing_{self.intervals[3]}"
        lbx[self.index[end]] = ubx[self.index[end]] = 0.0
        return lbx, ubx

    def apex_m(self, w: np.ndarray) -> float:
        return float(self._apex_fn(w))

    def row_values(self, w: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.asarray(self._g_fn(w, p)).ravel()

    def find_rows(self, label: str, phase: str | None = None) -> list[Row]:
        """The row blocks whose label starts with ``label`` (in ``phase`` if given)."""
        return [
            r for r in self.rows if r.label.startswith(label) and (phase is None or r.phase == phase)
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
            }
            if warm:
                opts.update(
                    {
                        "ipopt.warm_start_init_point": "yes",
                        "ipopt.warm_start_bound_push": 1e-6,
                        "ipopt.warm_start_bound_frac": 1e-6,
                        "ipopt.warm_start_slack_bound_push": 1e-6,
                        "ipopt.warm_start_slack_bound_frac": 1e-6,
                        "ipopt.warm_start_mult_bound_push": 1e-6,
                        "ipopt.mu_init": 1e-5,
                    }
                )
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
            f"'{worst.label}'" + (f" in {worst.phase}" if worst.phase else "")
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
            success=bool(stats.get("success", False)),
            iterations=int(stats.get("iter_count", -1)),
            solve_time_s=elapsed,
            max_violation=float(viol.max()) if len(viol) else 0.0,
            worst=worst_text,
            raw={"w": x, "lam_x": lam_x, "lam_g": lam_g},
        )
