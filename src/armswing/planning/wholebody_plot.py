"""``plan.png`` of a whole-body plan: its CoM, momentum, joints, torques and ground forces."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from armswing.fslip.plot import draw_panels, save_figure
from armswing.wholebody import WholeBodyPlan
from armswing.wholebody.model import N_BASE
from armswing.wholebody.plan import PHASE_NAMES

PHASE_COLOURS = {
    "push_flat": "#e8f0fa",
    "push_toe": "#d2e2f5",
    "flight": "#fbf3e0",
    "landing": "#e6f4e6",
}


def plot_whole_body_plan(plan: WholeBodyPlan, path: str | Path, samples: int = 400) -> Path:
    """Save a 3 x 2 grid against time to ``path``: CoM position and velocity, the pitch
    momentum, the merged joints' angles and torques, the toe and heel forces; phases
    shaded (push-off flat, on the toe, flight, landing)."""
    t = np.linspace(0.0, plan.duration_s, samples)
    s = [plan.sample(float(x)) for x in t]
    joints = np.array([x.q[N_BASE:] for x in s])
    torques = np.array([x.tau_nm for x in s])
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    com = np.array([x.com_position_in_world_m for x in s])
    vel = np.array([x.com_velocity_in_world_m_s for x in s])
    panels = [
        (axes[0, 0], "CoM position [m]", [("x", com[:, 0]), ("z", com[:, 1])]),
        (axes[0, 1], "CoM velocity [m/s]", [("xd", vel[:, 0]), ("zd", vel[:, 1])]),
        (
            axes[1, 0],
            "pitch momentum L_y [N m s]",
            [("L_y", np.array([x.centroidal_momentum[2] for x in s]))],
        ),
        (
            axes[1, 1],
            "ground force [N]",
            [
                ("toe z", np.array([x.toe_force_n[1] for x in s])),
                ("heel z", np.array([x.heel_force_n[1] for x in s])),
                ("toe x", np.array([x.toe_force_n[0] for x in s])),
            ],
        ),
        (
            axes[2, 0],
            "joint angle [rad]",
            [(n, joints[:, i]) for i, n in enumerate(plan.joint_names)],
        ),
        (
            axes[2, 1],
            "joint torque (both sides) [N m]",
            [(n, torques[:, i]) for i, n in enumerate(plan.joint_names)],
        ),
    ]
    starts = np.concatenate(([0.0], np.cumsum(plan.phase_durations_s)))
    spans = [(starts[k], starts[k + 1], PHASE_COLOURS[p]) for k, p in enumerate(PHASE_NAMES)]
    draw_panels(axes, t, panels, spans, legend_size=7)
    arms = "AS (arm swing)" if plan.arm_swing else "NAS (no arm swing)"
    fig.suptitle(
        f"whole-body jump plan ({plan.robot}), {arms}, least {plan.objective}: "
        f"apex {plan.apex_m:.3f} m, d = {plan.distance_m:g} m, "
        f"joint work {plan.positive_work_j:.1f} J"
    )
    return save_figure(fig, path)
