"""The first guess of the whole-body program, from the F-SLIP plan of the same target.

The F-SLIP plan (:func:`armswing.fslip.plan_jump`) gives the phase times and the CoM
path. The joints are guessed by interpolating the robot's postures (crouch -> extended over
the push-off, extended in flight, extended -> standing over the landing, each with a
smoothstep); the base is placed so that the soles sit at their ground points in the stance
phases, and so that the CoM follows the F-SLIP CoM in flight. Velocities and accelerations
are finite differences; the contact forces split ``m (a_com + g)`` between toe and heel;
the torques solve the joints' rows of the dynamics with those forces.
"""

from __future__ import annotations

import math

import numpy as np

from armswing.errors import ArmswingError
from armswing.fslip import Plan, fslip_params_from_robot, plan_jump
from armswing.wholebody.model import N_BASE
from armswing.wholebody.transcription import PHASES, Objective, WholeBodyNlp

TOE_SHARE_OF_PUSH = 0.2  # of the F-SLIP jumping phase, guessed with the heel lifted


def _smoothstep(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def phase_times(
    nlp: WholeBodyNlp, height_m: float, distance_m: float, arm_swing: bool
) -> tuple[np.ndarray, Plan | None]:
    """Guessed phase durations (4,) [s] from the F-SLIP plan (or a ballistic estimate if
    the F-SLIP planner finds none), and that plan (or None)."""
    robot = nlp.model.robot
    plan: Plan | None = None
    try:
        plan = plan_jump(fslip_params_from_robot(robot), height_m, distance_m, arm_swing)
        push = plan.takeoff_s
        flight = plan.touchdown_s - plan.takeoff_s
        landing = plan.duration_s - plan.touchdown_s
    except ArmswingError:
        g = nlp.model.gravity_m_s2
        push, flight, landing = 0.35, 2.0 * math.sqrt(2.0 * max(height_m, 0.02) / g), 0.4
    durations = np.array(
        [(1.0 - TOE_SHARE_OF_PUSH) * push, TOE_SHARE_OF_PUSH * push, flight, landing]
    )
    bounds = np.array(nlp.settings.duration_bounds_s)
    return np.clip(durations, bounds[:, 0] + 1e-3, bounds[:, 1] - 1e-3), plan


def initial_guess(
    nlp: WholeBodyNlp, height_m: float, distance_m: float, arm_swing: bool
) -> np.ndarray:
    """A full variable vector (n_w,) for ``nlp`` aiming at apex ``height_m``, ``distance_m``."""
    model, robot = nlp.model, nlp.model.robot
    durations, plan = phase_times(nlp, height_m, distance_m, arm_swing)
    postures = {
        name: model.from_3d(robot.posture(name)) for name in ("crouch", "extended", "standing")
    }
    times = [0.0]
    blend: list[tuple[np.ndarray, np.ndarray, float]] = []
    blend.append((postures["crouch"], postures["extended"], 0.0))
    t0 = 0.0
    push = durations[0] + durations[1]
    for p, n in enumerate(nlp.intervals):
        t = t0 + np.linspace(0.0, durations[p], n + 1)
        times.extend(t[1:].tolist())
        for ti in t[1:]:
            if p <= 1:
                blend.append((postures["crouch"], postures["extended"], ti / push))
            elif p == 2:
                blend.append((postures["extended"], postures["extended"], 0.0))
            else:
                s = (ti - t0) / durations[3]
                blend.append((postures["extended"], postures["standing"], s))
        t0 += durations[p]
    t_knots = np.array(times)
    q = np.array([a + (b - a) * _smoothstep(np.array(s)) for a, b, s in blend])
    q[0] = nlp.q_start
    com_start = np.array(model.com_fn(nlp.q_start)).ravel()
    k_flight = range(nlp.starts[2] + 1, nlp.starts[3])
    for k in range(1, nlp.n_knots):
        q[k, 2] = 0.0
        if k in k_flight and plan is not None:
            want = np.asarray(plan.sample(float(t_knots[k])).com_position_in_world_m)
            want = want - np.asarray(plan.sample(0.0).com_position_in_world_m) + com_start
            q[k, 0:2] += want - np.array(model.com_fn(q[k])).ravel()
        else:
            landed = k >= nlp.starts[3] or (k in k_flight)
            toe_want = nlp.toe_start_m[0] + (distance_m if landed else 0.0)
            toe = np.array(model.toe_fn(q[k])).ravel()
            q[k, 0] += toe_want - toe[0]
            q[k, 1] -= toe[1]
    v = np.gradient(q, t_knots, axis=0)
    v[0] = 0.0
    v[-1] = 0.0
    w = np.zeros(nlp.n_w)
    w[nlp.index["T"]] = durations
    mg = nlp.weight_n
    for k in range(nlp.n_knots):
        w[nlp.index[f"q{k}"]] = q[k]
        w[nlp.index[f"v{k}"]] = v[k]
    for p, phase in enumerate(PHASES):
        for i in [*range(nlp.intervals[p]), -1] if phase == "landing" else range(nlp.intervals[p]):
            k = nlp.starts[p] + i
            if i < 0:  # the final rest's hold
                qm, vm, a = q[-1], np.zeros(nlp.nq), np.zeros(nlp.nq)
                names = {c: f"f_{c}_hold" for c in nlp.contacts[phase]}
                u_name = "u_hold"
            else:
                qm, vm = 0.5 * (q[k] + q[k + 1]), 0.5 * (v[k] + v[k + 1])
                a = (v[k + 1] - v[k]) / max(t_knots[k + 1] - t_knots[k], 1e-6)
                names = {c: f"f_{c}_{phase}_{i}" for c in nlp.contacts[phase]}
                u_name = f"u_{phase}_{i}"
            id_k = np.array(model.inverse_dynamics(qm, vm, a)).ravel()
            contacts = nlp.contacts[phase]
            base_force = id_k[0:2] / mg
            rhs = np.zeros(nlp.nq)
            for c in contacts:
                f = base_force / len(contacts)
                f[1] = max(f[1], 0.0)
                f[0] = float(np.clip(f[0], -nlp.friction * f[1], nlp.friction * f[1]))
                w[nlp.index[names[c]]] = f
                jac = np.array(
                    (model.toe_jacobian_fn if c == "toe" else model.heel_jacobian_fn)(qm)
                )
                rhs += jac.T @ (mg * f)
            tau = (id_k - rhs)[N_BASE:]
            u = np.clip(tau / nlp.peaks, -0.99, 0.99) if nlp.nj else np.zeros(0)
            w[nlp.index[u_name]] = u
            if nlp.objective is Objective.WORK and i >= 0:
                work = nlp.peaks * u * (q[k + 1] - q[k])[N_BASE:]
                w[nlp.index[f"s_{phase}_{i}"]] = np.maximum(work, 0.0) + 1e-4
    return w
