"""What machine a benchmark ran on: its CPU and the BLAS settings that change its results.

Absolute times differ several-fold between machines; a benchmark prints this beside its
figures, so that a ratio measured in one run is read with the machine it came from.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict[str, Any]:
    """The CPU, its core count, Python's version and the OpenBLAS variables in force."""
    return {
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
        "numba_cpu_name": os.environ.get("NUMBA_CPU_NAME"),
    }


__all__ = ["cpu_name", "machine"]
