"""A figure of a plan's trajectories (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from armswing.fslip.plan import PHASES, Plan

PHASE_COLOURS = {"jumping": "#dce9f7", "flight": "#f7f3dc", "landing": "#e0f2de"}


def plot_plan(plan: Plan, path: str | Path, samples: int = 600) -> Path:
    """Save a 4 x 2 grid of the plan's trajectories against time to ``path`` (PNG, SVG, ...).

    Panels: CoM position, velocity, acceleration (x and z), leg length, leg angle, flywheel
    angle and rate, flywheel torque, leg force; phases shaded.
    """
    t = np.linspace(0.0, plan.duration_s, samples)
    s = plan.sample_many(t)
    fig, axes = plt.subplots(4, 2, figsize=(11, 11), sharex=True)
    panels = [
        (
            axes[0, 0],
            "CoM position [m]",
            [("x", s["com_position_in_world_m"][:, 0]), ("z", s["com_position_in_world_m"][:, 1])],
        ),
        (
            axes[0, 1],
            "CoM velocity [m/s]",
            [
                ("xd", s["com_velocity_in_world_m_s"][:, 0]),
                ("zd", s["com_velocity_in_world_m_s"][:, 1]),
            ],
        ),
        (
            axes[1, 0],
            "CoM acceleration [m/s$^2$]",
            [
                ("xdd", s["com_acceleration_in_world_m_s2"][:, 0]),
                ("zdd", s["com_acceleration_in_world_m_s2"][:, 1]),
            ],
        ),
        (
            axes[1, 1],
            "leg length r [m]",
            [("r", s["leg_length_m"]), ("rest length r0", s["rest_length_m"])],
        ),
        (axes[2, 0], "leg angle beta [rad]", [("beta", s["leg_angle_rad"])]),
        (
            axes[2, 1],
            "flywheel angle [rad], rate [rad/s]",
            [("theta", s["flywheel_angle_rad"]), ("thetad", s["flywheel_rate_rad_s"])],
        ),
        (axes[3, 0], "flywheel torque tau [N m]", [("tau", s["flywheel_torque_nm"])]),
        (axes[3, 1], "leg force Fs [N]", [("Fs", s["leg_force_n"])]),
    ]
    for ax, ylabel, curves in panels:
        for phase in PHASES:
            ax.axvspan(
                plan.phase_start_s[phase],
                plan.phase_end_s[phase],
                color=PHASE_COLOURS[phase],
                zorder=0,
            )
        for label, values in curves:
            ax.plot(t, values, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    arms = "AS (arm swing)" if plan.arm_swing else "NAS (no arm swing)"
    fig.suptitle(
        f"F-SLIP jump plan, {arms}: h = {plan.height_m:g} m, d = {plan.distance_m:g} m, "
        f"cost (eq. 11) = {plan.cost:.4f}; phases: jumping | flight | landing"
    )
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
