"""One AS jump through the Python API: configure, simulate, save, read the result.

    python examples/jump.py [OUT_DIR]

The same as ``armswing jump --arms on --height 0.15 --distance 0.1 --out OUT_DIR``,
without the progress bar. The run directory holds ``log.parquet`` (one row per control
tick, docs/log-format.md) and ``run.json``; analyse it later without re-simulating.
"""

from __future__ import annotations

import sys
from pathlib import Path

from armswing.experiment.config import JumpConfig
from armswing.experiment.runner import run_jump, save_outcome


def main(out_dir: Path) -> None:
    config = JumpConfig(scenario="AS", height_m=0.15, distance_m=0.10)
    outcome = run_jump(config)
    save_outcome(outcome, out_dir)  # add video=True for jump.mp4 and filmstrip.png

    result = outcome.metadata["result"]
    print(f"motion height {result['height_m']:.3f} m, distance {result['distance_m']:.3f} m")
    print(f"time to rest after touch-down: {result['time_to_rest_s']} s, fell: {result['fell']}")
    print(f"phase switches [s]: {result['phase_switch_times_s']}")

    # Any logged column by name, one value per control tick.
    com_z_m = outcome.log.column("com_z_m")
    print(f"CoM height from {com_z_m.min():.3f} m to {com_z_m.max():.3f} m; wrote {out_dir}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs/example-as"))
