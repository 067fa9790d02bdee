"""The noise seeds of ``armswing compare``: one sweep over the profiles and seeds.

Every profile's AS and NAS jumps are run once per noise seed by
:func:`armswing.sweep.engine.run_sweep` (Dask, parallel, resumable), as one grid sweep
whose factor is ``controller`` (one cluster start for all), into ``DIR/seeds/`` (a sweep
directory: ``sweep.json``, ``cells/*.parquet``, ``results.parquet``; ``armswing
sweep-report DIR/seeds`` reads it). Each profile's rows become its
:class:`~armswing.evaluation.spread.ProfileSpread`. A directory left by a compare of
another config, other profiles or another armswing version is replaced (it is compare's
own output).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from armswing import __version__
from armswing.errors import ConfigError
from armswing.evaluation.spread import ProfileSpread, SeedsSetup, profile_spread
from armswing.experiment.config import JumpConfig

SEEDS_DIR = "seeds"
DEFAULT_SEEDS = 5
DEFAULT_NOISE_Q_RAD = 1e-4
"""Joint position noise of the seeds [rad]: about an encoder's resolution (a 16-bit
absolute encoder resolves 2 pi / 65536 = 9.6e-5 rad)."""


@dataclass(frozen=True)
class SeedsOptions:
    """How many seeds, at which joint position noise [rad], on how many workers."""

    n_seeds: int = DEFAULT_SEEDS
    noise_q_rad: float = DEFAULT_NOISE_Q_RAD
    workers: int | None = None

    def __post_init__(self) -> None:
        if isinstance(self.n_seeds, bool) or not isinstance(self.n_seeds, int) or self.n_seeds < 0:
            raise ConfigError(f"--seeds must be an integer >= 0, got {self.n_seeds!r}")
        if not (self.noise_q_rad >= 0.0 and self.noise_q_rad < float("inf")):
            raise ConfigError(f"--noise-q must be a finite number >= 0, got {self.noise_q_rad!r}")
        if self.n_seeds > 0 and self.noise_q_rad == 0.0:
            raise ConfigError(
                "--noise-q is 0: the seeds would be identical runs; give a noise level or --seeds 0"
            )
        if self.workers is not None and self.workers < 0:
            raise ConfigError(f"--workers must be >= 0, got {self.workers}")


def noisy(config: JumpConfig, noise_q_rad: float) -> JumpConfig:
    """``config`` with joint position noise ``noise_q_rad``; its other noise fields kept."""
    noise = replace(config.perturbation.noise, joint_position_rad=noise_q_rad)
    return replace(config, perturbation=replace(config.perturbation, noise=noise))


def seeds_setup(config: JumpConfig, options: SeedsOptions) -> SeedsSetup:
    """What metrics.json records of the seeds: their number and every noise field's level."""
    noise = asdict(noisy(config, options.noise_q_rad).perturbation.noise)
    noise.pop("seed")
    return SeedsSetup(options.n_seeds, {k: float(v) for k, v in noise.items()})


def _stale(directory: Path, digest: str) -> bool:
    record = directory / "sweep.json"
    if not record.is_file():
        return False
    try:
        old = json.loads(record.read_text())
    except (OSError, json.JSONDecodeError):
        return True
    return bool(old.get("digest") != digest or old.get("armswing_version") != __version__)


def run_seeds(
    config: JumpConfig,
    profiles: tuple[str, ...],
    options: SeedsOptions,
    directory: Path,
    say: Callable[[str], None],
    quiet: bool,
) -> dict[str, ProfileSpread]:
    """Run (or reuse) the seeds of ``config`` under each of ``profiles`` into
    ``directory``; each profile's spread."""
    from armswing.sweep.cell import metric_columns
    from armswing.sweep.engine import read_dataset, run_sweep
    from armswing.sweep.spec import Factor, seeds_sweep_spec

    spec = seeds_sweep_spec(
        "compare-seeds",
        noisy(config, options.noise_q_rad),
        tuple(range(options.n_seeds)),
        (Factor("controller", values=profiles),),
    )
    if _stale(directory, spec.digest()):
        say(f"armswing compare: {directory} holds seeds of another config; running them again")
        shutil.rmtree(directory)
    summary = run_sweep(spec, directory, workers=options.workers, quiet=quiet)
    counts = ", ".join(f"{n} {s}" for s, n in sorted(summary.statuses.items()))
    say(
        f"armswing compare: seeds: {summary.cells} runs ({counts}); ran {summary.ran}, "
        f"reused {summary.reused}, {summary.wall_s:.1f} s"
    )
    ids = {c.cell_id for c in spec.cells}
    rows = [r for r in read_dataset(directory).to_pylist() if r["cell_id"] in ids]
    return {
        p: profile_spread([r for r in rows if r["controller"] == p], metric_columns())
        for p in profiles
    }


__all__ = [
    "DEFAULT_NOISE_Q_RAD",
    "DEFAULT_SEEDS",
    "SEEDS_DIR",
    "SeedsOptions",
    "noisy",
    "run_seeds",
    "seeds_setup",
]
