"""The nominal logs that a refactor must leave byte-identical (issues 26 and 27).

    python benchmarks/nominal_logs.py write DIR      # run the nominal jumps into DIR
    python benchmarks/nominal_logs.py compare A B    # cmp every log.parquet of A and B

The jumps: Purple AS and NAS, the minibiped AS and NAS, iCub AS and NAS (each at its
nominal target of :data:`armswing.experiment.margins.NOMINAL_TARGETS`), and Purple's 3-jump AS series at 0.10 / 0.10 m. ``compare``
prints one JSON line per log and exits 1 if any differs or is missing.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import subprocess
import sys
from pathlib import Path

MINI = ["--height", "0.08", "--distance", "0.05"]  # NOMINAL_TARGETS of margins.py
ICUB = ["--height", "0.05", "--distance", "0.033"]

JUMPS: dict[str, list[str]] = {
    "purple_as": ["jump", "--robot", "purple", "--arms", "on"],
    "purple_nas": ["jump", "--robot", "purple", "--arms", "off"],
    "minibiped_as": ["jump", "--robot", "minibiped", "--arms", "on", *MINI],
    "minibiped_nas": ["jump", "--robot", "minibiped", "--arms", "off", *MINI],
    "icub_as": ["jump", "--robot", "icub", "--arms", "on", *ICUB],
    "icub_nas": ["jump", "--robot", "icub", "--arms", "off", *ICUB],
    "purple_series_as": [
        "hop", "--robot", "purple", "--arms", "on", "--count", "3",
        "--height", "0.10", "--distance", "0.10",
    ],
}  # fmt: skip


def write(out_dir: Path) -> None:
    """Run every nominal jump into ``out_dir/NAME``."""
    for name, args in JUMPS.items():
        cmd = [sys.executable, "-m", "armswing.cli", *args, "--out", str(out_dir / name)]
        cmd += ["--force", "--quiet"]
        subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)


def logs(run_dir: Path) -> list[Path]:
    """Every ``log.parquet`` under ``run_dir``, relative to it, sorted."""
    return sorted(p.relative_to(run_dir) for p in run_dir.rglob("log.parquet"))


def compare(a: Path, b: Path) -> bool:
    """Whether every log of ``a`` is byte-identical to the same log of ``b``."""
    same = True
    names = sorted(set(logs(a)) | set(logs(b)))
    if not names:
        print(json.dumps({"error": f"no log.parquet under {a} or {b}"}))
        return False
    for rel in names:
        pa, pb = a / rel, b / rel
        ok = pa.exists() and pb.exists() and filecmp.cmp(pa, pb, shallow=False)
        same &= ok
        print(json.dumps({"log": str(rel), "identical": ok}))
    return same


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("write")
    w.add_argument("out", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.command == "write":
        write(args.out)
        return 0
    return 0 if compare(args.a, args.b) else 1


if __name__ == "__main__":
    sys.exit(main())
