"""The paper's evaluation system (sec. V): agility, stability, energy, and the report.

* :mod:`~armswing.experiment.run_log`: the run directory format and :func:`load_run`;
* :mod:`~armswing.evaluation.metrics`: the metrics as pure functions (eq. 37, ...);
* :mod:`~armswing.evaluation.summary`: every metric of a run, ``metrics.json``;
* :mod:`~armswing.evaluation.tables`, :mod:`~armswing.evaluation.figures`: Tables I-III
  and Figs. 4-12;
* :mod:`~armswing.evaluation.report`: :func:`write_report` (all files + report.html);
* :mod:`~armswing.evaluation.synthetic`: synthetic runs with known answers.

``armswing compare`` (:mod:`armswing.cli.compare`) runs the jumps and writes the report.
"""

from armswing.evaluation.metrics import (
    PhaseTimes,
    StabilizationTime,
    absolute_joint_work_j,
    apex_height_m,
    foot_slip_m,
    hdma_m_per_s,
    joint_power_w,
    limb_power_w,
    phase_times_s,
    settling_time_s,
    stabilization_time_s,
    tlse_integral,
    tlse_sum,
    vertical_jumping_agility_m_per_s,
)
from armswing.evaluation.report import write_report
from armswing.evaluation.summary import (
    EvaluationConfig,
    ScenarioMetrics,
    evaluate_run,
    metrics_json_text,
)
from armswing.evaluation.synthetic import SyntheticJump, make_synthetic_run, write_synthetic_run
from armswing.experiment.run_log import Run, RunLogError, load_run, write_run

__all__ = [
    "EvaluationConfig",
    "PhaseTimes",
    "Run",
    "RunLogError",
    "ScenarioMetrics",
    "StabilizationTime",
    "SyntheticJump",
    "absolute_joint_work_j",
    "apex_height_m",
    "evaluate_run",
    "foot_slip_m",
    "hdma_m_per_s",
    "joint_power_w",
    "limb_power_w",
    "load_run",
    "make_synthetic_run",
    "metrics_json_text",
    "phase_times_s",
    "settling_time_s",
    "stabilization_time_s",
    "tlse_integral",
    "tlse_sum",
    "vertical_jumping_agility_m_per_s",
    "write_report",
    "write_run",
    "write_synthetic_run",
]
