"""The evaluation of jump series (``armswing hop``), AS beside NAS, in its own report.

Per jump of each series (from its run.json ``series`` record and its log): the reached
height and distance against the jump's target (the landing error), HDMA (eq. 37 per
jump), the joint work of the jump (|tau qd| over its rows, ``jump_index``), the heading
(base yaw) and CoM height at its touch-down (their drift over the series), and for the
series: the time from the last touch-down to rest. AS minus NAS is given jump by jump
where both series reached that jump. Pure functions of the logs; :func:`write_series_report`
draws the figure and writes ``series.json`` and ``report.html`` (the report kit's page,
:mod:`armswing.evaluation.report_kit`), which opens with the jump-by-jump AS vs NAS
table (:func:`answer_table`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from armswing import __version__
from armswing.errors import OutputError
from armswing.evaluation import report_kit as kit
from armswing.evaluation.figures import PAPER_STYLE, PNG_DPI, SCENARIO_COLORS
from armswing.evaluation.metrics import absolute_joint_work_j
from armswing.experiment.run_log import Run, load_run
from armswing.outputs import atomic_directory

SERIES_FILE = "series.json"


def base_yaw_rad(qx: np.ndarray, qy: np.ndarray, qz: np.ndarray, qw: np.ndarray) -> np.ndarray:
    """Heading of the base: yaw of its (x, y, z, w) quaternion [rad]."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def jump_energy_j(run: Run) -> dict[int, float]:
    """Absolute joint work of each jump's rows (``jump_index``) [J]."""
    index = run.column("jump_index").astype(int)
    t = run.time_s
    tau = np.stack([run.column(f"tau_{j}_nm") for j in run.joint_names], axis=1)
    qd = np.stack([run.column(f"qd_{j}_rad_s") for j in run.joint_names], axis=1)
    out = {}
    for k in np.unique(index):
        rows = index == k
        out[int(k)] = float(absolute_joint_work_j(t[rows], tau[rows], qd[rows]).sum())
    return out


def series_evaluation(run: Run) -> dict[str, Any]:
    """Every per-jump and per-series figure of one series run (module docstring)."""
    meta = run.metadata
    series = meta.get("series")
    if not series:
        raise OutputError(
            f"run '{meta.get('scenario', '?')}' is not a jump series: its run.json has no "
            "'series' record (run it with armswing hop)"
        )
    t = run.time_s
    yaw = base_yaw_rad(
        run.column("base_qx"), run.column("base_qy"), run.column("base_qz"), run.column("base_qw")
    )
    com_z = run.column("com_z_m")
    energy = jump_energy_j(run)
    jumps = []
    for j in series["jumps"]:
        i = min(int(np.searchsorted(t, j["touchdown_s"] - 1e-9)), len(t) - 1)
        jumps.append(
            {
                "jump": j["jump"],
                "height_m": j["height_m"],
                "distance_m": j["distance_m"],
                "target_height_m": j.get("target_height_m"),
                "target_distance_m": j.get("target_distance_m"),
                "height_error_m": j["height_m"] - j["target_height_m"],
                "distance_error_m": j["distance_m"] - j["target_distance_m"],
                "hdma_m_per_s": j["hdma_m_per_s"],
                "energy_j": energy.get(j["jump"], math.nan),
                "touchdown_yaw_rad": float(yaw[i]),
                "touchdown_com_height_m": float(com_z[i]),
                "replan_wall_s": (j.get("replan") or {}).get("wall_s"),
                "replan_budget_s": (j.get("replan") or {}).get("budget_s"),
            }
        )
    result = meta["result"]
    rest = result["phase_switch_times_s"].get("rest")
    last_touchdown = series["jumps"][-1]["touchdown_s"] if series["jumps"] else math.nan
    return {
        "scenario": meta["scenario"],
        "targets": series["targets"],
        "jumps": jumps,
        "jumps_done": series["jumps_done"],
        "fallback": series["fallback"],
        "fell": result["fell"],
        "time_last_touchdown_to_rest_s": (rest - last_touchdown) if rest is not None else None,
        "heading_drift_rad": jumps[-1]["touchdown_yaw_rad"] - float(yaw[0]) if jumps else None,
        "com_height_drift_m": (
            jumps[-1]["touchdown_com_height_m"] - jumps[0]["touchdown_com_height_m"]
            if jumps
            else None
        ),
        "min_speed_between_jumps_m_s": series["min_speed_between_jumps_m_s"],
        "replan_max_wall_s": series["replan_max_wall_s"],
    }


def as_minus_nas(as_eval: dict[str, Any], nas_eval: dict[str, Any]) -> list[dict[str, Any]]:
    """Per jump both series reached: AS minus NAS of height, distance, HDMA and energy."""
    nas = {j["jump"]: j for j in nas_eval["jumps"]}
    out = []
    for j in as_eval["jumps"]:
        other = nas.get(j["jump"])
        if other is None:
            continue
        out.append(
            {
                "jump": j["jump"],
                **{
                    key: j[key] - other[key]
                    for key in ("height_m", "distance_m", "hdma_m_per_s", "energy_j")
                },
            }
        )
    return out


def _draw(runs: dict[str, Run], path_png: Path, path_svg: Path) -> None:
    with mpl.rc_context(PAPER_STYLE):
        fig = Figure(figsize=(6.0, 2.4), layout="constrained")
        ax = fig.add_subplot()
        for scenario, run in runs.items():
            ax.plot(
                run.column("com_x_m"),
                run.column("com_z_m"),
                color=SCENARIO_COLORS.get(scenario, "k"),
                label=scenario,
            )
        ax.set_xlabel("CoM x [m]")
        ax.set_ylabel("CoM z [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend()
        fig.savefig(path_png, dpi=PNG_DPI, metadata={"Software": None})
        fig.savefig(path_svg, metadata={"Date": None, "Creator": None})


ANSWER_QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("height_m", "height [m]", ".3f"),
    ("distance_m", "distance [m]", ".3f"),
    ("hdma_m_per_s", "HDMA [m/s]", ".3f"),
    ("energy_j", "joint work [J]", ".1f"),
)
"""The quantities of the answer table: key, label, format."""


def series_status(evaluation: dict[str, Any]) -> str:
    """A series' outcome in words: fell, fallback landing, or ok."""
    if evaluation["fell"]:
        return "fell"
    return "fallback landing" if evaluation["fallback"] else "ok"


def answer_table(evaluations: dict[str, dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """The report's answer, jump by jump: per quantity each series' value and AS - NAS
    (where both reached the jump; ``-`` where a series did not reach it)."""
    scenarios = [s for s in ("AS", "NAS") if s in evaluations]
    both = len(scenarios) == 2
    by_jump = {s: {j["jump"]: j for j in evaluations[s]["jumps"]} for s in scenarios}
    jumps = sorted({k for s in scenarios for k in by_jump[s]})
    columns = ["jump", "target (height / distance) [m]"]
    for _, label, _ in ANSWER_QUANTITIES:
        columns += [f"{s} {label}" for s in scenarios]
        if both:
            columns.append(f"AS - NAS {label}")
    rows = []
    for k in jumps:
        reached = [by_jump[s].get(k) for s in scenarios]
        target = next(j for j in reached if j is not None)
        row = [str(k), f"{target['target_height_m']:.3f} / {target['target_distance_m']:.3f}"]
        for key, _, fmt in ANSWER_QUANTITIES:
            row += [format(j[key], fmt) if j is not None else "-" for j in reached]
            if both:
                a, n = reached
                row.append(format(a[key] - n[key], "+" + fmt) if a and n else "-")
        rows.append(row)
    return columns, rows


def _per_series_table(scenario: str, evaluation: dict[str, Any]) -> kit.Markup:
    rows = []
    for j in evaluation["jumps"]:
        replan = (
            f"{j['replan_wall_s'] * 1e3:.0f} / {j['replan_budget_s'] * 1e3:.0f}"
            if j["replan_wall_s"] is not None
            else "-"
        )
        rows.append(
            (
                str(j["jump"]),
                f"{j['height_m']:.3f} ({j['target_height_m']:.3f})",
                f"{j['distance_m']:.3f} ({j['target_distance_m']:.3f})",
                f"{j['hdma_m_per_s']:.3f}",
                f"{j['energy_j']:.1f}",
                f"{j['touchdown_yaw_rad']:+.3f}",
                replan,
            )
        )
    return kit.table_html(
        (
            "jump",
            "height [m] (target)",
            "distance [m] (target)",
            "HDMA [m/s]",
            "joint work [J]",
            "yaw at touch-down [rad]",
            "replan [ms] / budget [ms]",
        ),
        rows,
        caption=f"{scenario}: each jump",
        table_id=f"series-{scenario}",
    )


def _outcome_text(evaluation: dict[str, Any]) -> str:
    rest = evaluation["time_last_touchdown_to_rest_s"]
    heading = evaluation["heading_drift_rad"]
    drift = evaluation["com_height_drift_m"]
    return (
        f"{evaluation['jumps_done']} of {len(evaluation['targets'])} jumps "
        f"({series_status(evaluation)}); from the last touch-down to rest: "
        f"{f'{rest:.3f} s' if rest is not None else 'not at rest'}; heading drift "
        f"{f'{heading:+.3f} rad' if heading is not None else 'n/a'}; CoM height drift at "
        f"touch-down {f'{drift:+.3f} m' if drift is not None else 'n/a'}."
    )


def series_report_html(evaluations: dict[str, dict[str, Any]], figure: str) -> str:
    """The page: the jump-by-jump AS vs NAS answer table first, then each series."""
    columns, rows = answer_table(evaluations)
    answer = kit.join(
        [
            kit.table_html(
                columns,
                rows,
                caption="Jump by jump: " + " vs ".join(evaluations) + " (AS - NAS where both "
                "reached the jump)",
                table_id="answer",
                answer=True,
            ),
            kit.bullets(f"{s}: {_outcome_text(e)}" for s, e in evaluations.items()),
        ]
    )
    sections = [
        kit.Section(
            f"{scenario}: {evaluation['jumps_done']} of {len(evaluation['targets'])} jumps "
            f"({series_status(evaluation)})",
            _per_series_table(scenario, evaluation),
            f"series-{scenario}-section",
        )
        for scenario, evaluation in evaluations.items()
    ]
    sections.append(
        kit.Section(
            "The CoM paths",
            kit.figure_html(
                figure, "CoM path (x, z) of each series", alt="CoM path of the series", wide=True
            ),
        )
    )
    return kit.render_page(
        title="armswing: jump series",
        heading="armswing: jump series, AS beside NAS",
        answer=answer,
        sections=sections,
        footer=kit.Markup("all numbers in <code>{}</code>").format(SERIES_FILE),
    )


def write_series_report(run_dirs: dict[str, Path], out: Path) -> Path:
    """Evaluate the series in ``run_dirs`` (scenario -> run directory) into ``out``."""
    runs = {scenario: load_run(d) for scenario, d in run_dirs.items()}
    evaluations = {scenario: series_evaluation(run) for scenario, run in runs.items()}
    document: dict[str, Any] = {"armswing_version": __version__, "series": evaluations}
    if "AS" in evaluations and "NAS" in evaluations:
        document["as_minus_nas"] = as_minus_nas(evaluations["AS"], evaluations["NAS"])
    with atomic_directory(out) as tmp:
        _draw(runs, tmp / "series_com.png", tmp / "series_com.svg")
        (tmp / SERIES_FILE).write_text(
            json.dumps(document, indent=2, sort_keys=True, default=float) + "\n"
        )
        (tmp / "report.html").write_text(
            series_report_html(evaluations, "series_com.png"), encoding="utf-8"
        )
    return out / "report.html"
