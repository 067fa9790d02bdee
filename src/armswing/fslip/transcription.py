"""Direct transcription of the two stance phases (paper sec. III-A and III-C) for IPOPT.

Each stance phase is a nonlinear program over ``N`` knots, equally spaced in a fixed
duration ``T`` (``dT = T / (N - 1)``):

- variables: the state ``X_i = (x, z, xd, zd, theta, thetad)`` and the control
  ``U_i = (r0, tau, x_cop)`` at every knot (``x`` and the foot ``x_cop``, the centre of
  pressure within the sole, in the phase frame: world for the jumping phase, the landing
  foot's midpoint for the landing phase) (and, for the jumping phase, the take-off velocity
  ``(vx, vz)``, the flight time and the touchdown CoM height);
- trapezoidal dynamics ``X_{i+1} - X_i = dT/2 (f(X_i, U_i) + f(X_{i+1}, U_{i+1}))`` with
  ``f`` from eqs. (1)-(4);
- at every knot: leg length in ``[r_crouch, r_extended]``, leg force ``0 <= Fs <= F_max``,
  in a speed-limited program the legs' joint speed and torque-speed limits
  (:func:`leg_speed_rows`, after knot 0, and the touch-down's yield),
  unilateral contact ``Fz >= 0``, friction cone eq. (10) ``|Fx| <= mu Fz``, leg angle
  ``|x_rel| <= tan(beta_max) z``; bounds of eq. (8) on ``thetad``, of eq. (9) on
  ``thetadd = tau / I`` (a bound on ``tau``), and the flywheel angle range;
- cost eq. (11): ``sum_i (c1 rdd_i^2 + c2 tau_i^2) dT``, plus a small CoP-rate term
  ``c_cop sum_i ((x_cop,i+1 - x_cop,i) / dT)^2 dT`` (an addition, for a smooth CoP).

Jumping phase (sec. III-A): starts at rest in the crouch; ends at take-off with the leg
extended (in a speed-limited program: at a take-off leg length, a variable within the leg
range, which is the touch-down leg length too), the take-off velocity of eqs. (6)-(7) equal to the NLP's take-off variables,
and these tied by the ballistic flight to the target (parameters ``h``, ``d``):
apex ``z_stand + h``, touchdown with the foot at the capture point (eqs. 12-13) and the
landing foot at ``x0 + d`` (the final rest is above it, so the CoM travels ``d``); the
flywheel, coasting in flight, must stay in its angle range until touchdown, and be able
to stop within it after touchdown (braking at the eq. 9 bound).

Landing phase (sec. III-C): starts at the touchdown state; ends at the static final
configuration, eqs. (14)-(16): ``z_N = z^d``, ``zd_N = x_N = xd_N = thetad_N = 0``,
``Fs_N = m g``, plus ``tau_N = 0`` and the CoP under the foot midpoint (rest needs zero
acceleration; additions).

Each program is built once per (phase, parameters, settings) and cached; the target and
the initial state enter through parameters and variable bounds.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

import casadi as ca
import numpy as np

from armswing.fslip.flight import capture_point_m
from armswing.fslip.model import (
    NU,
    NX,
    fslip_accelerations,
    ground_reaction_force_n,
    leg_geometry,
    leg_length_acceleration_m_s2,
    spring_force_n,
)
from armswing.fslip.params import FslipParams, PlannerSettings

INF = math.inf


class StancePhase(Enum):
    JUMPING = "jumping"
    LANDING = "landing"
    REBOUND = "rebound"
    """A stance of a jump series: from a touch-down state to the next take-off (the
    jumping phase's program, started from the touch-down instead of the crouched rest)."""

    @property
    def ends_in_takeoff(self) -> bool:
        return self is not StancePhase.LANDING


# Jumping phase parameters p = (h, d, x0_world) and extra variables (take-off, flight).
JUMP_PARAMS = ("height_m", "distance_m", "start_com_x_m")
JUMP_EXTRAS = (
    "takeoff_vx_m_s",
    "takeoff_vz_m_s",
    "flight_duration_s",
    "touchdown_height_m",
    "takeoff_leg_length_m",
)


@dataclass(frozen=True)
class ConstraintRow:
    """What one row of the constraint vector g stands for (for error messages)."""

    label: str
    knot: int | None


@dataclass(frozen=True)
class NlpResult:
    """Raw result of one solve.

    Attributes:
        w: Primal solution (n,), physical units.
        raw: The solver's scaled primal solution and multipliers (``w``, ``lam_x``, ``lam_g``),
            to warm-start a later solve.
        cost: Objective value, eq. (11).
        status: IPOPT return status.
        iterations: IPOPT iterations.
        max_violation: Largest violation of g or of the variable bounds at ``w``.
        worst: Description of the most violated row.
        active: If infeasible: the limits at their bounds there (what stops the jump).
    """

    w: np.ndarray
    raw: dict[str, np.ndarray]
    cost: float
    status: str
    iterations: int
    max_violation: float
    worst: str
    active: str = ""


def _ipopt_options(settings: PlannerSettings, warm: bool) -> dict[str, Any]:
    opts: dict[str, Any] = {
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.linear_solver": "mumps",
        "ipopt.tol": settings.ipopt_tol,
        "ipopt.constr_viol_tol": settings.ipopt_constr_viol_tol,
        "ipopt.max_iter": settings.ipopt_max_iter,
        "ipopt.hessian_approximation": "exact",
    }
    if warm:
        opts.update({**IPOPT_WARM_START, "ipopt.mu_strategy": "adaptive", "ipopt.mu_init": 1e-6})
    return opts


IPOPT_WARM_START: dict[str, object] = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_bound_frac": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_frac": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
}
"""IPOPT's options for a start from a previous solution's primal and dual values (the
barrier parameter's start is each program's own)."""


class StanceNlp:
    """The transcribed NLP of one stance phase, built once; solve many times.

    Attributes:
        phase: Which stance phase.
        knots: N.
        dt_s: Knot spacing dT.
        n_w: Number of variables.
        rows: One :class:`ConstraintRow` per row of g.
        lbg, ubg: Bounds of g.
    """

    def __init__(
        self,
        phase: StancePhase,
        params: FslipParams,
        settings: PlannerSettings,
        speed_limited: bool = False,
    ) -> None:
        self.phase = phase
        self.params = params
        self.settings = settings
        self.speed_limited = speed_limited and params.leg_speed is not None
        jumping = phase.ends_in_takeoff
        self.extra_names = (
            () if not jumping else JUMP_EXTRAS if self.speed_limited else JUMP_EXTRAS[:-1]
        )
        N, T = {
            StancePhase.JUMPING: (settings.jump_knots, settings.jump_duration_s),
            StancePhase.LANDING: (settings.landing_knots, settings.landing_duration_s),
            StancePhase.REBOUND: (settings.rebound_knots, settings.rebound_duration_s),
        }[phase]
        self.knots = N
        self.duration_s = T
        self.dt_s = T / (N - 1)
        n_extra = len(self.extra_names)
        self.n_w = N * NX + N * NU + n_extra
        w = ca.SX.sym("w", self.n_w)
        p = ca.SX.sym("p", len(JUMP_PARAMS) if jumping else 1)
        self._w = w
        self._p = p
        m, inertia = params.mass_kg, params.flywheel_inertia_kg_m2
        k = settings.spring_stiffness_n_m
        g0, mg = params.gravity_m_s2, params.weight_n
        mu, tan_b = params.friction, math.tan(settings.leg_angle_limit_rad)
        dt = self.dt_s

        g_rows: list[Any] = []
        rows: list[ConstraintRow] = []
        lbg: list[float] = []
        ubg: list[float] = []

        def add(expr: Any, lo: float, hi: float, label: str, knot: int | None) -> None:
            g_rows.append(expr)
            rows.append(ConstraintRow(label, knot))
            lbg.append(lo)
            ubg.append(hi)

        speed_rows: list[Any] = []  # g >= 0; constraints only if speed_limited

        def add_speed(expr: Any, label: str, knot: int | None) -> None:
            speed_rows.append(expr)
            if self.speed_limited:
                add(expr, 0.0, INF, label, knot)

        # The torque variable is scaled by its limit (IPOPT converges faster on O(1) variables).
        self.scale = np.ones(self.n_w)
        for i in range(N):
            self.scale[self.control_index(i, 1)] = params.flywheel_torque_limit_nm
        X = [[w[self.state_index(i, j)] for j in range(NX)] for i in range(N)]
        U = [
            [w[self.control_index(i, j)] * self.scale[self.control_index(i, j)] for j in range(NU)]
            for i in range(N)
        ]
        F = []
        cost: Any = 0
        for i in range(N):
            x_com, z, xd, zd, _th, thd = X[i]
            r0, tau, cop = U[i]
            x = x_com - cop  # CoM relative to the foot (CoP)
            leg = leg_geometry(x, z)
            fs = spring_force_n(k, r0, leg.length_m)
            acc = fslip_accelerations(m, inertia, leg, fs, tau, g0)
            F.append([xd, zd, acc.xdd_m_s2, acc.zdd_m_s2, thd, acc.thetadd_rad_s2])
            fx, fz = ground_reaction_force_n(leg, fs, tau)
            rdd = leg_length_acceleration_m_s2(x, z, xd, zd, acc.xdd_m_s2, acc.zdd_m_s2)
            cost += (settings.c1 * rdd * rdd + settings.c2 * tau * tau) * dt  # eq. (11)
            if i + 1 < N:  # CoP smoothness (an addition to eq. 11)
                cop_rate = (U[i + 1][2] - cop) / dt
                cost += settings.cop_rate_weight * cop_rate * cop_rate * dt
            add(
                leg.length_m,
                params.leg_length_crouch_m,
                params.leg_length_extended_m,
                "leg length range [r_crouch, r_extended]",
                i,
            )
            add(
                fs / mg, 0.0, params.leg_force_limit_n / mg, "leg force 0 <= Fs <= F_max (eq. 4)", i
            )
            add(fz / mg, 0.0, INF, "unilateral contact Fz >= 0", i)
            add((mu * fz - fx) / mg, 0.0, INF, "friction cone Fx <= mu Fz (eq. 10)", i)
            add((mu * fz + fx) / mg, 0.0, INF, "friction cone -mu Fz <= Fx (eq. 10)", i)
            add(tan_b * z - x, 0.0, INF, "leg angle beta <= beta_max", i)
            add(tan_b * z + x, 0.0, INF, "leg angle beta >= -beta_max", i)
            if i > 0:  # knot 0 is the fixed start state
                for expr, label in leg_speed_rows(params, settings, x, z, xd, zd, fs):
                    add_speed(expr, label, i)
        for i in range(N - 1):
            for j in range(NX):
                add(
                    X[i + 1][j] - X[i][j] - 0.5 * dt * (F[i][j] + F[i + 1][j]),
                    0.0,
                    0.0,
                    "trapezoidal dynamics (eqs. 1-4)",
                    i,
                )
        if jumping:
            vx, vz, Tf, ztd = (w[N * NX + N * NU + j] for j in range(4))
            # The take-off (and touch-down) leg length: the extended leg, or a variable
            # within the leg's range where the legs' speed limits are constraints.
            r_to: Any = (
                w[N * NX + N * NU + 4] if self.speed_limited else params.leg_length_extended_m
            )
            h, d, x0 = p[0], p[1], p[2]
            xN, zN, xdN, zdN, thN, thdN = X[-1]
            add(
                leg_geometry(xN - U[-1][2], zN).length_m - r_to,
                0.0,
                0.0,
                "take-off at the take-off leg length"
                if self.speed_limited
                else "take-off with the leg extended",
                N - 1,
            )
            add(xdN - vx, 0.0, 0.0, "take-off velocity xd = xd^d (eq. (6))", N - 1)
            add(zdN - vz, 0.0, 0.0, "take-off velocity zd = zd^d (eq. (7))", N - 1)
            add(
                vz * vz - 2.0 * g0 * (params.com_height_standing_m + h - zN),
                0.0,
                0.0,
                "apex height z_stand + h",
                None,
            )
            add(
                zN + vz * Tf - 0.5 * g0 * Tf * Tf - ztd,
                0.0,
                0.0,
                "ballistic flight to touchdown",
                None,
            )
            add(vz - g0 * Tf, -INF, 0.0, "touchdown after the apex", None)
            add(
                ztd * ztd + vx * vx * ztd / g0 - r_to * r_to,
                0.0,
                0.0,
                "touchdown leg at the capture point (eqs. 12-13)",
                None,
            )
            # The touch-down leg (the take-off length, at the capture point) must be able to
            # yield at the touch-down speed: the landing starts within the joints' speeds.
            x_td = -capture_point_m(vx, ztd, g0)
            for expr, label in leg_speed_rows(params, settings, x_td, ztd, vx, vz - g0 * Tf, None):
                add_speed(expr, f"{label} at touchdown", None)
            add(
                xN + vx * Tf + capture_point_m(vx, ztd, g0) - (x0 + d),
                0.0,
                0.0,
                "landing foot at distance d",
                None,
            )
            add(
                thN + thdN * Tf,
                params.flywheel_angle_lower_rad,
                params.flywheel_angle_upper_rad,
                "flywheel angle range at touchdown",
                None,
            )
            # The landing must stop the arms within their range: braking at the largest
            # flywheel acceleration (eq. 9), a flywheel turning at thd stops
            # thd |thd| / (2 thdd_max) further on.
            thdd_max = params.flywheel_torque_limit_nm / params.flywheel_inertia_kg_m2
            add(
                thN + thdN * Tf + thdN * ca.fabs(thdN) / (2.0 * thdd_max),
                params.flywheel_angle_lower_rad,
                params.flywheel_angle_upper_rad,
                "flywheel can stop within its range after touchdown",
                None,
            )
        else:
            r0N, _tauN, copN = U[-1]
            xN, zN = X[-1][0], X[-1][1]
            fsN = spring_force_n(k, r0N, leg_geometry(xN - copN, zN).length_m)
            add(fsN / mg - 1.0, 0.0, 0.0, "final leg force Fs_N = m g (eq. (16))", N - 1)

        self.rows = tuple(rows)
        self.lbg = np.array(lbg)
        self.ubg = np.array(ubg)
        self._nlp = {"x": w, "p": p, "f": cost, "g": ca.vertcat(*g_rows)}
        self._g_fn = ca.Function("g", [w, p], [self._nlp["g"]])  # of the scaled variables
        self._speed_fn = ca.Function("speed", [w, p], [ca.vertcat(0.0, *speed_rows)])
        self._solvers: dict[bool, Any] = {}

    # ---------------------------------------------------------------- layout
    def state_index(self, knot: int, j: int) -> int:
        return knot * NX + j

    def control_index(self, knot: int, j: int) -> int:
        return self.knots * NX + knot * NU + j

    def extra_index(self, j: int) -> int:
        return self.knots * (NX + NU) + j

    def split(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(states (N, 6), controls (N, 2), extras) from a variable vector."""
        N = self.knots
        states = np.asarray(w[: N * NX]).reshape(N, NX)
        controls = np.asarray(w[N * NX : N * (NX + NU)]).reshape(N, NU)
        return states, controls, np.asarray(w[N * (NX + NU) :])

    def pack(self, states: np.ndarray, controls: np.ndarray, extras: np.ndarray) -> np.ndarray:
        return np.concatenate([np.ravel(states), np.ravel(controls), np.ravel(extras)])

    def variable_labels(self) -> list[str]:
        labels = []
        names = (
            "CoM x",
            "CoM z",
            "CoM xd",
            "CoM zd",
            "flywheel angle theta",
            "flywheel rate thetad (eq. 8)",
        )
        for i in range(self.knots):
            labels += [f"{n} at knot {i}" for n in names]
        for i in range(self.knots):
            labels += [
                f"rest length r0 at knot {i}",
                f"flywheel torque tau, thetadd = tau / I (eq. 9) at knot {i}",
                f"foot (CoP) x within the sole at knot {i}",
            ]
        return labels + list(self.extra_names)

    def speed_violation(self, w: np.ndarray, p: np.ndarray) -> float:
        """Largest violation of the legs' speed rows (:func:`leg_speed_rows`) at the physical
        variables ``w``, whether or not they are constraints of this program (0: within)."""
        rows = np.asarray(self._speed_fn(w / self.scale, p)).ravel()
        return float(max(0.0, -rows.min()))

    # ---------------------------------------------------------------- solve
    def solver(self, warm: bool) -> Any:
        if warm not in self._solvers:
            name = f"{self.phase.value}_{'warm' if warm else 'cold'}"
            self._solvers[warm] = ca.nlpsol(
                name, "ipopt", self._nlp, _ipopt_options(self.settings, warm)
            )
        return self._solvers[warm]

    def solve(
        self,
        w0: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        p: np.ndarray,
        warm: dict[str, np.ndarray] | None = None,
    ) -> NlpResult:
        """Solve from ``w0``, or warm from a previous result's ``raw`` vectors.

        ``w0``, ``lbx``, ``ubx`` and the result's ``w`` are in physical units; ``warm`` and
        the result's ``raw`` hold the solver's own (scaled) vectors.
        """
        use_warm = (
            warm is not None
            and len(warm.get("w", ())) == self.n_w
            and len(warm.get("lam_g", ())) == len(self.lbg)
        )
        args: dict[str, Any] = {
            "x0": w0 / self.scale,
            "lbx": lbx / self.scale,
            "ubx": ubx / self.scale,
            "lbg": self.lbg,
            "ubg": self.ubg,
            "p": p,
        }
        if use_warm and warm is not None:
            args["x0"] = warm["w"]
            args["lam_x0"] = warm["lam_x"]
            args["lam_g0"] = warm["lam_g"]
        solver = self.solver(use_warm)
        sol = solver(**args)
        stats = solver.stats()
        # IPOPT may end a hair outside its (relaxed) bounds: project, then check everything.
        raw = np.clip(np.asarray(sol["x"]).ravel(), args["lbx"], args["ubx"])
        violation, worst = self.violation(raw, args["lbx"], args["ubx"], p)
        return NlpResult(
            w=raw * self.scale,
            raw={
                "w": raw,
                "lam_x": np.asarray(sol["lam_x"]).ravel(),
                "lam_g": np.asarray(sol["lam_g"]).ravel(),
            },
            cost=float(sol["f"]),
            status=str(stats.get("return_status", "unknown")),
            iterations=int(stats.get("iter_count", -1)),
            max_violation=violation,
            worst=worst,
            active=(
                self.active_limits(raw, args["lbx"], args["ubx"], p)
                if violation > self.settings.constraint_check_tol
                else ""
            ),
        )

    def violation(
        self, w: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, p: np.ndarray
    ) -> tuple[float, str]:
        """Largest violation of g and of the variable bounds at ``w``, and what it is.

        All of ``w``, ``lbx``, ``ubx`` scaled; bound violations are reported in physical units.
        """
        g = np.asarray(self._g_fn(w, p)).ravel()
        vg = np.maximum(self.lbg - g, g - self.ubg)
        vx = np.maximum(lbx - w, w - ubx) * self.scale
        ig, ix = int(np.argmax(vg)), int(np.argmax(vx))
        if vg[ig] >= vx[ix]:
            row = self.rows[ig]
            where = f" at knot {row.knot}" if row.knot is not None else ""
            excess = f"{vg[ig]:.3g}"
            return float(vg[ig]), f"{row.label}{where} (off by {excess})"
        return float(vx[ix]), f"bound on {self.variable_labels()[ix]} (off by {vx[ix]:.3g})"

    def active_limits(
        self, raw: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, p: np.ndarray, tol: float = 1e-6
    ) -> str:
        """The inequality limits at their bounds at ``raw`` (scaled), by how many knots, as text."""
        g = np.asarray(self._g_fn(raw, p)).ravel()
        counts: dict[str, int] = {}
        for i, row in enumerate(self.rows):
            if self.lbg[i] < self.ubg[i] and min(g[i] - self.lbg[i], self.ubg[i] - g[i]) <= tol:
                counts[row.label] = counts.get(row.label, 0) + 1
        labels = self.variable_labels()
        for i in range(self.n_w):
            if lbx[i] < ubx[i] and min(raw[i] - lbx[i], ubx[i] - raw[i]) <= tol:
                label = labels[i].split(" at knot ")[0]
                counts[f"bound on {label}"] = counts.get(f"bound on {label}", 0) + 1
        if not counts:
            return "no limit at its bound"
        ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:3]
        return ", ".join(f"{label} at {n} knot{'s' if n > 1 else ''}" for label, n in ranked)


def _polyval(coefficients: tuple[float, ...], x: Any) -> Any:
    """Horner's rule on CasADi or NumPy values (numpy coefficient order)."""
    out: Any = 0.0
    for c in coefficients:
        out = out * x + c
    return out


def leg_speed_rows(
    params: FslipParams,
    settings: PlannerSettings,
    x: Any,
    z: Any,
    xd: Any,
    zd: Any,
    force_n: Any | None,
) -> list[tuple[Any, str]]:
    """Rows ``g >= 0`` of the legs' speed limits at one stance state (docs/paper-notes.md,
    "Leg speed limits"); none without :attr:`FslipParams.leg_speed`.

    With the leg length r, its rate ``r_dot = (x xd + z zd) / r``, the path rate
    ``rho(r) = dr/ds`` and, per leg joint, its path rate c, speeds ``w0`` (no load, times
    ``joint_speed_fraction``) and ``w_k = knee w0``, peak torque ``tau`` and torque per
    unit leg force ``a(r)`` (joint speed ``w = c r_dot / rho``):

    - extending against the torque-speed curve:
      ``a(r) F (w0 - w_k) <= tau (w0 - w)``, times ``rho``:
      ``tau (w0 rho - c r_dot) - a F (w0 - w_k) rho >= 0`` (at ``F = 0``: ``w <= w0``);
    - yielding (the leg shortening) within the no-load speed: ``w0 rho + c r_dot >= 0``.

    Rows are scaled by ``tau w0 rho(r_crouch)`` to O(1). ``force_n=None`` gives the
    yielding rows only (a state whose force is not a variable, the touch-down).
    """
    limits = params.leg_speed
    if limits is None:
        return []
    r: Any = ca.sqrt(x * x + z * z) if isinstance(x, ca.SX) else np.hypot(x, z)
    r_dot = (x * xd + z * zd) / r
    rho = _polyval(limits.extension_rate_poly, r)
    rho_scale = float(limits.extension_rate_m(params.leg_length_crouch_m))
    rows: list[tuple[Any, str]] = []
    f = settings.joint_speed_fraction
    for joint in limits.joints:
        w0 = f * joint.no_load_speed_rad_s
        span = (1.0 - joint.torque_speed_knee) * w0
        c, tau = joint.path_rate_rad, joint.peak_torque_nm
        if force_n is not None:
            a = _polyval(joint.torque_per_force_poly, r)
            rows.append(
                (
                    (tau * (w0 * rho - c * r_dot) - a * force_n * span * rho)
                    / (tau * w0 * rho_scale),
                    f"{joint.name} torque-speed limit on the leg's extension",
                )
            )
        rows.append(
            (
                (w0 * rho + c * r_dot) / (w0 * rho_scale),
                f"{joint.name} speed limit on the leg's yield",
            )
        )
    return rows


@functools.lru_cache(maxsize=16)
def stance_nlp(
    phase: StancePhase, params: FslipParams, settings: PlannerSettings, speed_limited: bool = False
) -> StanceNlp:
    """The cached :class:`StanceNlp` of a phase for given parameters, settings and mode."""
    return StanceNlp(phase, params, settings, speed_limited)
