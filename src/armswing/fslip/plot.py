"""A figure of a plan's trajectories (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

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
    spans = [(plan.phase_start_s[p], plan.phase_end_s[p], PHASE_COLOURS[p]) for p in PHASES]
    draw_panels(axes, t, panels, spans, legend_size=8)
    arms = "AS (arm swing)" if plan.arm_swing else "NAS (no arm swing)"
    fig.suptitle(
        f"F-SLIP jump plan, {arms}: h = {plan.height_m:g} m, d = {plan.distance_m:g} m, "
        f"cost (eq. 11) = {plan.cost:.4f}; phases: jumping | flight | landing"
    )
    return save_figure(fig, path)


Curves = list[tuple[str, np.ndarray]]


def draw_panels(
    axes: np.ndarray,
    t_s: np.ndarray,
    panels: list[tuple[Any, str, Curves]],
    spans: list[tuple[float, float, str]],
    legend_size: int,
) -> None:
    """Each panel ``(ax, ylabel, [(label, values), ...])`` over time ``t_s``, the phases as
    shaded ``spans`` ``(start, end, colour)`` behind, a grid and a legend; the bottom row's
    time axis labelled."""
    for ax, ylabel, curves in panels:
        for start, end, colour in spans:
            ax.axvspan(start, end, color=colour, zorder=0)
        for label, values in curves:
            ax.plot(t_s, values, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=legend_size)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")


def save_figure(fig: Any, path: str | Path) -> Path:
    """``fig`` laid out and written to ``path`` (its folder made if needed), then closed."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
