"""The short run-up the sweep tests give their cells (a ``[base.jump]`` table)."""

from __future__ import annotations

SHORT_BASE = """
[base.jump]
stand_s = 0.05
crouch_s = 0.4
settle_s = 0.05
timeout_after_touchdown_s = 1.0
record_after_rest_s = 0.0
landing_tolerance_m = 0.04
"""
"""Short jumps that come to rest (0.62 s after touch-down) within the time-out; this short
run-up lands Purple's 0.08 m jump up to 0.025 m short of d = 0.1 m (NAS; AS 0.017 m), so
the cells' target tolerance is 0.04 m (the sweep's mechanics are tested, not accuracy)."""
