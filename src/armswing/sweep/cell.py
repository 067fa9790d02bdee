"""One cell of a sweep: run its jump, evaluate it, and give one row of results.

:func:`run_cell` is what a Dask worker executes. It never raises: a jump that falls, never
takes off, does not come to rest, lands off its target, or fails (bad target, solver error,
diverged simulation, any exception) is a row whose ``status`` says so (:data:`STATUSES`:
``ok``, ``fell``, ``no_takeoff``, ``not_at_rest``, ``off_target``, ``error``) and whose
``message`` gives the one-line reason. The row holds the factor values, the scenario and
seed, every scalar metric of :func:`~armswing.evaluation.summary.evaluate_run` (null where
not computable), the wall time and the armswing version.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
import traceback
from functools import cache
from pathlib import Path
from typing import Any

import pyarrow as pa

from armswing import __version__
from armswing.experiment.status import RUN_STATUSES, status_message, status_of
from armswing.sweep.spec import Cell

STATUSES = (*RUN_STATUSES, "error")
"""A row's status: the run's (:mod:`armswing.experiment.status`: ok, fell, no_takeoff,
not_at_rest, off_target), or ``error`` for a cell that raised."""
ID_COLUMNS = ("cell_index", "cell_id", "scenario", "seed", "status", "message")


@cache
def reach_columns() -> tuple[str, ...]:
    """The columns of a ``[sweep] reach`` cell: the highest jump the cell's planner plans for
    its robot at its distance and scenario (:mod:`armswing.planning.reach`), and the jump's
    take-off budget (:mod:`armswing.evaluation.takeoff`), each term prefixed ``takeoff_``."""
    from armswing.wholebody.decomposition import TAKEOFF_TERMS

    return ("planned_highest_jump_m", *(f"takeoff_{f}" for f in TAKEOFF_TERMS))


RUN_COLUMNS = ("wall_s", "simulated_s", "armswing_version")


@cache
def metric_columns() -> tuple[str, ...]:
    """The scalar metric names of a run (from a synthetic jump with every phase), so every
    row of every sweep has the same columns."""
    from armswing.evaluation.summary import evaluate_run
    from armswing.evaluation.synthetic import make_synthetic_run, paper_like_synthetic_jumps

    run = make_synthetic_run(paper_like_synthetic_jumps()["AS"])
    values = evaluate_run(run).values
    return tuple(sorted(k for k, v in values.items() if not isinstance(v, dict)))


def _scalar(value: Any) -> float | None:
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, int | float):
        x = float(value)
        return x if math.isfinite(x) else None
    return None


def error_row(cell: Cell, message: str) -> dict[str, Any]:
    """A row of ``cell`` with status ``error``, ``message`` and no metric."""
    row: dict[str, Any] = {
        "cell_index": cell.index,
        "cell_id": cell.cell_id,
        "scenario": cell.scenario,
        "seed": cell.seed,
        **factor_values(cell),
        "status": "error",
        "message": message,
        "wall_s": math.nan,
        "simulated_s": math.nan,
        "armswing_version": __version__,
    }
    row.update(dict.fromkeys(metric_columns()))
    if cell.reach:
        row.update(dict.fromkeys(reach_columns()))
    return row


def reach_values(cell: Cell, run_dir: Path) -> dict[str, float | None]:
    """The ``reach`` columns of a finished cell (None where the jump never took off)."""
    from armswing.evaluation.takeoff import robot_of_run, takeoff_budget_of_run
    from armswing.experiment.run_log import load_run
    from armswing.planning.reach import highest_planned_jump_m

    run = load_run(run_dir)
    robot = robot_of_run(run)
    c = cell.config
    out: dict[str, float | None] = {
        "planned_highest_jump_m": highest_planned_jump_m(
            robot, c.planner, c.distance_m, c.arm_swing
        )
    }
    budget = takeoff_budget_of_run(run, robot)
    for column in reach_columns()[1:]:
        term = column.removeprefix("takeoff_")
        out[column] = None if budget is None else float(getattr(budget, term))
    return out


def run_cell(cell: Cell, keep_runs_dir: str | None = None) -> dict[str, Any]:
    """Run ``cell``'s jump and return its row (see the module docstring); never raises."""
    from armswing.evaluation.summary import evaluate_run
    from armswing.experiment.run_log import load_run
    from armswing.experiment.runner import make_run, save_outcome

    row = error_row(cell, "")
    metrics: dict[str, Any] = {}
    start = time.perf_counter()
    try:
        outcome = make_run(cell.config).run()
        result = outcome.metadata["result"]
        with tempfile.TemporaryDirectory(prefix="armswing-cell-") as tmp:
            run_dir = (
                Path(keep_runs_dir) / cell.cell_id
                if keep_runs_dir is not None
                else Path(tmp) / "run"
            )
            save_outcome(outcome, run_dir)
            metrics = evaluate_run(load_run(run_dir)).values
            if cell.reach:
                metrics = {**metrics, **reach_values(cell, run_dir)}
        row["simulated_s"] = float(result["simulated_s"])
        row["status"], row["message"] = row_status(result)
    except Exception as e:  # a cell's failure is a result of the sweep, not its end
        first = str(e).strip().splitlines()[0] if str(e).strip() else ""
        row["message"] = f"{type(e).__name__}: {first}" if first else type(e).__name__
        frames = traceback.extract_tb(e.__traceback__)
        if frames:
            row["message"] += f" (at {Path(frames[-1].filename).name}:{frames[-1].lineno})"
    row["wall_s"] = time.perf_counter() - start
    for name in (*metric_columns(), *(reach_columns() if cell.reach else ())):
        row[name] = _scalar(metrics.get(name))
    return row


def row_status(result: dict[str, Any]) -> tuple[str, str]:
    """A finished run's row status and message: run.json's ``result.status`` and its one
    line (empty for ``ok``)."""
    return status_of(result), status_message(result) or ""


def factor_values(cell: Cell) -> dict[str, Any]:
    """The cell's factor values as row values: a list (a series' targets) as JSON text."""
    return {
        name: json.dumps(value) if isinstance(value, list | tuple) else value
        for name, value in cell.factors.items()
    }


def row_schema(cell: Cell) -> pa.Schema:
    """The Arrow schema of a cell's row: the same for every cell of a sweep."""
    factor_fields = [
        pa.field(
            name,
            pa.string()
            if isinstance(value, str)
            else pa.bool_()
            if isinstance(value, bool)
            else pa.float64(),
        )
        for name, value in factor_values(cell).items()
    ]
    return pa.schema(
        [
            pa.field("cell_index", pa.int64()),
            pa.field("cell_id", pa.string()),
            pa.field("scenario", pa.string()),
            pa.field("seed", pa.int64()),
            *factor_fields,
            pa.field("status", pa.string()),
            pa.field("message", pa.string()),
            pa.field("wall_s", pa.float64()),
            pa.field("simulated_s", pa.float64()),
            pa.field("armswing_version", pa.string()),
            *[pa.field(name, pa.float64()) for name in metric_columns()],
            *[pa.field(name, pa.float64()) for name in (reach_columns() if cell.reach else ())],
        ]
    )


def row_table(row: dict[str, Any], schema: pa.Schema) -> pa.Table:
    """One row as an Arrow table of ``schema`` (factor numbers as floats)."""
    columns = {}
    for f in schema:
        value = row.get(f.name)
        if pa.types.is_floating(f.type) and value is not None:
            value = float(value) if math.isfinite(float(value)) else None  # null: not computed
        columns[f.name] = pa.array([value], type=f.type)
    return pa.table(columns, schema=schema)


__all__ = [
    "STATUSES",
    "error_row",
    "metric_columns",
    "reach_columns",
    "reach_values",
    "row_schema",
    "row_status",
    "row_table",
    "run_cell",
]
