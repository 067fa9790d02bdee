"""Run a sweep's cells on Dask (or in this process), resumably, into a Parquet dataset.

The sweep directory::

    DIR/sweep.json          what the sweep is: name, factors, cell count, spec digest
    DIR/spec.toml           the spec as given
    DIR/cells/<id>.parquet  one file per finished cell, written atomically (the dataset)
    DIR/runs/<id>/          each cell's run directory, with --keep-runs
    DIR/results.parquet     every cell's row in cell order, once all cells are done

A cell's file appears whole or not at all (written to a hidden temporary name, then
renamed), so a sweep killed at any instant (even ``kill -9``) loses only the cells that
were running; run again, it runs only the cells without a file. A spec that changed (other
cells, or another base config) is refused in the old directory. The dataset is read with
``pyarrow.dataset.dataset("DIR/cells")``, ``pandas.read_parquet("DIR/cells")``,
``polars.read_parquet("DIR/cells/*.parquet")`` or DuckDB's
``read_parquet('DIR/cells/*.parquet')``.

Execution: by default a Dask ``LocalCluster`` with one single-threaded worker process per
core; ``scheduler`` submits to a running Dask cluster instead (its workers must see DIR
only with ``keep_runs``: rows come back to this process, which writes them).
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import pyarrow as pa
import pyarrow.parquet as pq

from armswing import __version__
from armswing.errors import ConfigError, OutputError
from armswing.outputs import check_output_dir
from armswing.sweep.cell import error_row, row_schema, row_table, run_cell
from armswing.sweep.spec import Cell, SweepSpec

SWEEP_FILE = "sweep.json"
SPEC_COPY = "spec.toml"
CELLS_DIR = "cells"
RUNS_DIR = "runs"
RESULTS_FILE = "results.parquet"
REPORT_DIR = "report"
OWN_ENTRIES = (SWEEP_FILE, SPEC_COPY, CELLS_DIR, RUNS_DIR, RESULTS_FILE, REPORT_DIR)
FORMAT = "armswing-sweep-dir/1"


@dataclass(frozen=True)
class SweepSummary:
    """What a finished :func:`run_sweep` did."""

    directory: Path
    cells: int
    ran: int
    reused: int
    statuses: dict[str, int]
    wall_s: float
    start_s: float = 0.0
    """Of ``wall_s``, the time to start the cluster (or connect to it) [s]."""


def _write_atomic(path: Path, write: Callable[[Path], object]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def sweep_record(spec: SweepSpec) -> dict[str, Any]:
    """The content of ``sweep.json``."""
    return {
        "format": FORMAT,
        "name": spec.name,
        "design": spec.design,
        "factors": list(spec.factor_names),
        "scenarios": list(spec.scenarios),
        "seeds": list(spec.seeds) if spec.seeds is not None else None,
        "cells": len(spec.cells),
        "base_wbc": base_wbc_table(spec),
        "digest": spec.digest(),
        "armswing_version": __version__,
    }


def base_wbc_table(spec: SweepSpec) -> dict[str, Any]:
    """The base config's controller as a jump config's ``[wbc]`` table: its profile, its
    switches and its settings (a tuning sweep's report writes its best tuning from it)."""
    base = spec.base
    return {"profile": base.controller, **base.controller_switches, **base.wbc}


def prepare_directory(spec: SweepSpec, out: Path, force: bool = False) -> list[Cell]:
    """Create or check the sweep directory; the cells still to run.

    Raises:
        OutputError: ``out`` holds files that are not a sweep's (see ``force``).
        ConfigError: ``out`` holds a sweep of another spec (or another armswing version).
    """
    out = Path(out)
    check_output_dir(out, "sweep", OWN_ENTRIES, force)
    record_path = out / SWEEP_FILE
    record = sweep_record(spec)
    if record_path.is_file():
        try:
            old = json.loads(record_path.read_text())
        except (OSError, json.JSONDecodeError):
            old = {}
        if old.get("digest") != record["digest"]:
            raise ConfigError(
                f"--out '{out}' holds the sweep '{old.get('name', '?')}' of another spec (its "
                "cells or base config differ); give a new --out, or run the spec it was made with"
            )
        if old.get("armswing_version") != __version__:
            raise ConfigError(
                f"--out '{out}' was swept with armswing {old.get('armswing_version')}, this is "
                f"{__version__}: its cells would mix versions; give a new --out"
            )
    else:
        (out / CELLS_DIR).mkdir(parents=True, exist_ok=True)
        if spec.text:
            _write_atomic(out / SPEC_COPY, lambda p: p.write_text(spec.text))
        _write_atomic(
            record_path, lambda p: p.write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
        )
    cells_dir = out / CELLS_DIR
    cells_dir.mkdir(parents=True, exist_ok=True)
    for stale in cells_dir.glob(".*.tmp"):
        stale.unlink()  # a write that a killed sweep left behind
    return [c for c in spec.cells if not (cells_dir / f"{c.cell_id}.parquet").is_file()]


def write_cell(out: Path, cell: Cell, row: dict[str, Any]) -> Path:
    """Write one cell's row to ``out/cells/<id>.parquet``, atomically."""
    path = Path(out) / CELLS_DIR / f"{cell.cell_id}.parquet"
    table = row_table(row, row_schema(cell))
    _write_atomic(path, lambda p: pq.write_table(table, p))
    return path


def read_dataset(out: Path) -> pa.Table:
    """Every finished cell's row, in cell order."""
    files = sorted((Path(out) / CELLS_DIR).glob("*.parquet"))
    if not files:
        raise OutputError(f"'{out}' holds no finished sweep cell ({CELLS_DIR}/*.parquet)")
    table = pa.concat_tables([pq.read_table(f) for f in files])
    return table.sort_by("cell_index")


class SweepProgress:
    """``sweep NAME  12/324 cells  3 failed  2.4 cells/min  ETA 2h10m`` on stderr."""

    def __init__(self, name: str, total: int, done: int, stream: TextIO | None, quiet: bool):
        self.name, self.total, self.done, self.failed = name, total, done, 0
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()
        self.ran = 0

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = self.ran / elapsed * 60.0 if elapsed > 0 and self.ran else 0.0
        left = self.total - self.done
        eta = _duration(left / rate * 60.0) if rate > 0 else "?"
        return (
            f"sweep {self.name}  {self.done}/{self.total} cells  {self.failed} failed  "
            f"{rate:.1f} cells/min  ETA {eta}"
        )

    def update(self, status: str) -> None:
        self.done += 1
        self.ran += 1
        self.failed += status != "ok"
        if self.quiet:
            return
        end = "" if self.tty else "\n"
        self.stream.write(("\r" if self.tty else "") + self.line() + end)
        self.stream.flush()

    def close(self) -> None:
        if self.tty and not self.quiet and self.ran:
            self.stream.write("\n")
            self.stream.flush()


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m" if h else f"{m}m{s:02d}s"


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    keep_runs: bool = False,
    quiet: bool = False,
    force: bool = False,
    stream: TextIO | None = None,
) -> SweepSummary:
    """Run every cell of ``spec`` that ``out`` does not hold yet (see the module docstring).

    Args:
        spec: The sweep.
        out: The sweep directory.
        workers: Worker processes of the local cluster (default: one per core); 0 runs the
            cells one after the other in this process, without Dask.
        scheduler: Address of a running Dask scheduler to submit to instead.
        keep_runs: Also keep each cell's run directory under ``out/runs``.
        quiet: No dashboard link and no progress.
        force: Accept an ``out`` that holds foreign files.
    """
    out = Path(out)
    start = time.perf_counter()
    missing = prepare_directory(spec, out, force)
    runs_dir = None
    if keep_runs:
        runs_dir = out / RUNS_DIR
        runs_dir.mkdir(exist_ok=True)
    progress = SweepProgress(
        spec.name, len(spec.cells), len(spec.cells) - len(missing), stream, quiet
    )
    keep = str(runs_dir.resolve()) if runs_dir is not None else None
    start_s = 0.0
    try:
        if not missing:
            _say(quiet, f"sweep {spec.name}: all {len(spec.cells)} cells are done in {out}")
        elif workers == 0 and scheduler is None:
            for cell in missing:
                row = run_cell(cell, keep)
                write_cell(out, cell, row)
                progress.update(row["status"])
        else:
            start_s = _run_on_dask(missing, out, workers, scheduler, keep, quiet, progress)
    finally:
        progress.close()
    table = read_dataset(out)
    done_ids = set(table.column("cell_id").to_pylist())
    if all(c.cell_id in done_ids for c in spec.cells):
        ids = {c.cell_id for c in spec.cells}
        mask = pa.array([i in ids for i in table.column("cell_id").to_pylist()])
        table = table.filter(mask)
        _write_atomic(out / RESULTS_FILE, lambda p: pq.write_table(table, p))
    statuses: dict[str, int] = {}
    for status in table.column("status").to_pylist():
        statuses[status] = statuses.get(status, 0) + 1
    return SweepSummary(
        directory=out,
        cells=len(spec.cells),
        ran=len(missing),
        reused=len(spec.cells) - len(missing),
        statuses=statuses,
        wall_s=time.perf_counter() - start,
        start_s=start_s,
    )


def _run_on_dask(
    cells: Iterable[Cell],
    out: Path,
    workers: int | None,
    scheduler: str | None,
    keep: str | None,
    quiet: bool,
    progress: SweepProgress,
) -> float:
    """Run ``cells`` on Dask, writing each row as it comes; returns the start-up time [s]."""
    from dask.distributed import Client, LocalCluster, as_completed

    start = time.perf_counter()
    cluster = None
    if scheduler is not None:
        client = Client(scheduler)
    else:
        n = workers if workers is not None else (os.cpu_count() or 1)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        if cluster is not None:
            client.wait_for_workers(n_workers)
        start_s = time.perf_counter() - start
        _say(quiet, f"dask dashboard: {client.dashboard_link} ({n_workers} workers)")
        by_key = {}
        futures = []
        for cell in cells:
            future = client.submit(run_cell, cell, keep, key=f"armswing-cell-{cell.cell_id}")
            by_key[future.key] = cell
            futures.append(future)
        for future in as_completed(futures):
            cell = by_key[future.key]
            try:
                row = future.result()
            except Exception as e:  # the worker died or Dask gave the task up
                row = error_row(
                    cell, f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
                )
            write_cell(out, cell, row)
            progress.update(row["status"])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return start_s


__all__ = [
    "CELLS_DIR",
    "RESULTS_FILE",
    "SweepSummary",
    "prepare_directory",
    "read_dataset",
    "run_sweep",
    "write_cell",
]
