"""Figs. 4-12 of the paper from logged AS and NAS runs, in a paper-like style.

Each figure overlays AS and NAS, marks the phase boundaries (take-off, rest) with thin
dotted lines in the run's colour, and labels its axes with units. Figures are drawn
with matplotlib's object API on the Agg backend (no pyplot, no display), serif fonts,
3.5 in wide, and saved as PNG (300 dpi) and SVG with fixed metadata, so that the same
logs give the same files.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.typing import RcKeyType

from armswing.evaluation import metrics as m
from armswing.evaluation.summary import EvaluationConfig, ScenarioMetrics
from armswing.experiment.run_log import Run

#: Colour of each scenario in every figure.
SCENARIO_COLORS: dict[str, str] = {"AS": "#1f4e9c", "NAS": "#c0392b"}
FIGURE_WIDTH_IN = 3.5
FIGURE_HEIGHT_IN = 2.6
PNG_DPI = 300
#: Time shown after take-off in the jumping-phase figures [s].
AFTER_TAKEOFF_S = 0.05
#: Time shown before touch-down in the landing-phase figures [s].
BEFORE_TOUCHDOWN_S = 0.05

PAPER_STYLE: dict[RcKeyType, Any] = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif", "Times New Roman", "Times"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 8.0,
    "axes.labelsize": 8.0,
    "axes.titlesize": 8.0,
    "legend.fontsize": 7.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "lines.linewidth": 0.8,
    "axes.linewidth": 0.5,
    "xtick.major.width": 0.5,
    "ytick.major.width": 0.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "legend.frameon": False,
    "svg.hashsalt": "armswing",
    "svg.fonttype": "path",
}


@dataclass(frozen=True)
class FigureFile:
    """One written figure.

    Attributes:
        number: The paper's figure number (4-12).
        caption: The paper's caption, with what we plot.
        png: Path of the PNG file.
        svg: Path of the SVG file.
    """

    number: int
    caption: str
    png: Path
    svg: Path


@dataclass(frozen=True)
class _Context:
    runs: Mapping[str, Run]
    metrics: Mapping[str, ScenarioMetrics]
    config: EvaluationConfig


def _phase_time(ctx: _Context, scenario: str, key: str) -> float:
    return ctx.metrics[scenario].get(key)


def _jumping_window(ctx: _Context, scenario: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(mask, time since push-off onset) of the jumping phase plus a little flight."""
    run = ctx.runs[scenario]
    t0 = _phase_time(ctx, scenario, "jumping_onset_s")
    t_to = _phase_time(ctx, scenario, "takeoff_time_s")
    if not math.isfinite(t0):
        return None
    end = t_to + AFTER_TAKEOFF_S if math.isfinite(t_to) else float(run.time_s[-1])
    mask = (run.time_s >= t0) & (run.time_s <= end)
    return mask, run.time_s[mask] - t0


def _landing_window(ctx: _Context, scenario: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(mask, time since touch-down) from just before touch-down to the end of the log."""
    run = ctx.runs[scenario]
    t_td = _phase_time(ctx, scenario, "touchdown_time_s")
    if not math.isfinite(t_td):
        return None
    mask = run.time_s >= t_td - BEFORE_TOUCHDOWN_S
    return mask, run.time_s[mask] - t_td


def _mark(ax: Axes, x: float, scenario: str, label: str | None = None) -> None:
    if math.isfinite(x):
        ax.axvline(
            x, color=SCENARIO_COLORS.get(scenario, "k"), linestyle=":", linewidth=0.6, label=label
        )


def _finish(ax: Axes, xlabel: str, ylabel: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.axhline(0.0, color="0.6", linewidth=0.4, zorder=0)
    _legend(ax)


LEGEND_WIDE_LABEL = 18  # labels longer than this go two to a row, so the legend fits


def _legend(ax: Axes) -> None:
    """A compact legend above the axes, so it never hides a curve."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(
            handles,
            labels,
            loc="lower center",
            bbox_to_anchor=(0.5, 1.0),
            ncols=3 if max(len(label) for label in labels) <= LEGEND_WIDE_LABEL else 2,
            fontsize=5.5,
            handlelength=1.8,
            columnspacing=1.0,
            borderaxespad=0.2,
        )


def _velocity_jumping(column: str, ref: str, ylabel: str) -> Callable[[Axes, _Context], None]:
    def draw(ax: Axes, ctx: _Context) -> None:
        for scenario, run in ctx.runs.items():
            window = _jumping_window(ctx, scenario)
            if window is None:
                continue
            mask, tt = window
            color = SCENARIO_COLORS.get(scenario, "k")
            ax.plot(tt, run.column(column)[mask], color=color, label=scenario)
            ax.plot(
                tt,
                run.column(ref)[mask],
                color=color,
                linestyle="--",
                linewidth=0.5,
                label=f"{scenario} plan",
            )
            stance = _phase_time(ctx, scenario, "stance_duration_s")
            _mark(ax, stance, scenario, f"{scenario} take-off")
        _finish(ax, "time since push-off onset [s]", ylabel)

    return draw


def _velocity_landing(name: str, column: str, ylabel: str) -> Callable[[Axes, _Context], None]:
    def draw(ax: Axes, ctx: _Context) -> None:
        threshold = ctx.config.thresholds()[name]
        ax.axhspan(-threshold, threshold, color="0.88", linewidth=0, zorder=0, label="rest band")
        for scenario, run in ctx.runs.items():
            window = _landing_window(ctx, scenario)
            if window is None:
                continue
            mask, tt = window
            ax.plot(
                tt,
                run.column(column)[mask],
                color=SCENARIO_COLORS.get(scenario, "k"),
                label=scenario,
            )
            _mark(
                ax,
                ctx.metrics[scenario].get("stabilization_time_s"),
                scenario,
                f"{scenario} at rest",
            )
        _finish(ax, "time since touch-down [s]", ylabel)

    return draw


def _lower_limb_power(ax: Axes, ctx: _Context) -> None:
    for scenario, run in ctx.runs.items():
        window = _jumping_window(ctx, scenario)
        if window is None:
            continue
        mask, tt = window
        legs = run.legs_trunk_joints
        power = m.limb_power_w(
            run.joint_matrix("tau_", "_nm", legs), run.joint_matrix("qd_", "_rad_s", legs)
        )
        ax.plot(tt, power[mask], color=SCENARIO_COLORS.get(scenario, "k"), label=scenario)
        _mark(ax, _phase_time(ctx, scenario, "stance_duration_s"), scenario, f"{scenario} take-off")
    _finish(ax, "time since push-off onset [s]", r"lower-limb power $\sum|\tau\dot q|$ [W]")


def _arm_angles(landing: bool) -> Callable[[Axes, _Context], None]:
    def draw(ax: Axes, ctx: _Context) -> None:
        styles = ("-", "--", "-.", ":")
        for scenario, run in ctx.runs.items():
            window = _landing_window(ctx, scenario) if landing else _jumping_window(ctx, scenario)
            if window is None:
                continue
            mask, tt = window
            for k, joint in enumerate(run.swing_joints):
                ax.plot(
                    tt,
                    run.column(f"q_{joint}_rad")[mask],
                    color=SCENARIO_COLORS.get(scenario, "k"),
                    linestyle=styles[k % len(styles)],
                    label=f"{scenario} {joint}",
                )
            if landing:
                _mark(ax, ctx.metrics[scenario].get("stabilization_time_s"), scenario)
            else:
                _mark(ax, _phase_time(ctx, scenario, "stance_duration_s"), scenario)
        xlabel = "time since touch-down [s]" if landing else "time since push-off onset [s]"
        _finish(ax, xlabel, "swing-arm joint angle [rad]")

    return draw


def _pitch_moment(ax: Axes, ctx: _Context) -> None:
    _velocity_landing("pitch", "hg_pitch_n_m_s", "pitch centroidal momentum [N m s]")(ax, ctx)


def _energy(ax: Axes, ctx: _Context) -> None:
    groups = (
        ("legs + trunk", "energy_legs_trunk_j"),
        ("arms", "energy_arms_j"),
        ("total", "energy_total_j"),
    )
    scenarios = list(ctx.runs)
    width = 0.8 / max(len(scenarios), 1)
    x = np.arange(len(groups))
    for k, scenario in enumerate(scenarios):
        heights = [ctx.metrics[scenario].get(key) for _, key in groups]
        offset = (k - (len(scenarios) - 1) / 2.0) * width
        bars = ax.bar(
            x + offset,
            heights,
            width=width * 0.95,
            label=scenario,
            color=SCENARIO_COLORS.get(scenario, "k"),
            linewidth=0,
        )
        ax.bar_label(bars, fmt="%.1f", fontsize=6, padding=1)
    ax.set_xticks(x, [name for name, _ in groups])
    ax.set_ylabel(r"absolute joint work $\int|\tau\dot q|\,dt$ [J]")
    ax.margins(y=0.15)
    _legend(ax)


#: The figures: (paper figure number, file stem, caption, drawing function).
FIGURES: tuple[tuple[int, str, str, Callable[[Axes, _Context], None]], ...] = (
    (
        4,
        "fig04_vx_jumping",
        "Fig. 4. vx in jumping phase (CoM, world frame; dashed: plan).",
        _velocity_jumping("com_vx_m_per_s", "ref_com_vx_m_per_s", "CoM $v_x$ [m/s]"),
    ),
    (
        5,
        "fig05_vz_jumping",
        "Fig. 5. vz in jumping phase (CoM, world frame; dashed: plan).",
        _velocity_jumping("com_vz_m_per_s", "ref_com_vz_m_per_s", "CoM $v_z$ [m/s]"),
    ),
    (
        6,
        "fig06_lower_limb_power",
        "Fig. 6. Lower limbs power (sum of |tau qd| over legs and trunk joints).",
        _lower_limb_power,
    ),
    (
        7,
        "fig07_arm_angles_jumping",
        "Fig. 7. Arm angles in jumping phase (swing joints).",
        _arm_angles(landing=False),
    ),
    (
        8,
        "fig08_vx_landing",
        "Fig. 8. vx in landing phase (grey: rest band).",
        _velocity_landing("vx", "com_vx_m_per_s", "CoM $v_x$ [m/s]"),
    ),
    (
        9,
        "fig09_vz_landing",
        "Fig. 9. vz in landing phase (grey: rest band).",
        _velocity_landing("vz", "com_vz_m_per_s", "CoM $v_z$ [m/s]"),
    ),
    (
        10,
        "fig10_pitch_moment",
        "Fig. 10. Pitch moment: pitch centroidal angular momentum after touch-down.",
        _pitch_moment,
    ),
    (
        11,
        "fig11_arm_angles_landing",
        "Fig. 11. Arm angles in landing phase (swing joints).",
        _arm_angles(landing=True),
    ),
    (
        12,
        "fig12_energy",
        "Fig. 12. Energy cost: absolute joint work, legs + trunk and arms.",
        _energy,
    ),
)


def write_figures(
    runs: Mapping[str, Run],
    metrics: Mapping[str, ScenarioMetrics],
    out_dir: Path,
    config: EvaluationConfig | None = None,
) -> list[FigureFile]:
    """Draw Figs. 4-12 into ``out_dir`` as ``<stem>.png`` and ``<stem>.svg``.

    Args:
        runs: Scenario (``"AS"``, ``"NAS"``) -> run; drawn in this order.
        metrics: Scenario -> its metrics (phase times, rest times, energy).
        out_dir: Folder for the files (created if needed).
        config: The evaluation config whose rest bands are drawn.
    """
    ctx = _Context(runs=runs, metrics=metrics, config=config or EvaluationConfig())
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[FigureFile] = []
    with mpl.rc_context(PAPER_STYLE):
        for number, stem, caption, draw in FIGURES:
            fig = Figure(figsize=(FIGURE_WIDTH_IN, FIGURE_HEIGHT_IN), layout="constrained")
            ax = fig.add_subplot()
            draw(ax, ctx)
            png, svg = out_dir / f"{stem}.png", out_dir / f"{stem}.svg"
            fig.savefig(png, dpi=PNG_DPI, metadata={"Software": None})
            fig.savefig(svg, metadata={"Date": None, "Creator": None})
            written.append(FigureFile(number, caption, png, svg))
    return written
