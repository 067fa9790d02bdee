"""A one-line text progress bar of a jump run on stderr, quiet when it is not a terminal.

:class:`ProgressBar` is a :data:`armswing.experiment.run.Progress` callback,
``bar(time_s, expected_end_s, phase)``; it redraws one line in place::

    jump AS [##########..........]  1.32 / 2.70 s  crouch

The expected end is the plan's rest time plus the landing time-out, so a run that comes to
rest early ends before the bar is full; :meth:`ProgressBar.close` ends the line.
"""

from __future__ import annotations

import sys
from typing import TextIO

BAR_WIDTH_CHARS = 30


class ProgressBar:
    """Draws the progress of a run on ``stream`` (default stderr).

    Args:
        label: Text before the bar (e.g. ``"jump AS"``).
        stream: Where to draw; nothing is drawn unless it is a terminal (``isatty()``).
        quiet: Draw nothing at all.
    """

    def __init__(self, label: str, stream: TextIO | None = None, quiet: bool = False) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = not quiet and callable(isatty) and bool(isatty())
        self._drawn = False

    def __call__(self, time_s: float, expected_end_s: float, phase: str) -> None:
        """Redraw the bar at simulated time ``time_s`` [s] of ``expected_end_s`` [s]."""
        if not self.enabled:
            return
        self.stream.write("\r" + format_bar(self.label, time_s, expected_end_s, phase))
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """End the bar's line (so that the next output starts on a fresh line)."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def format_bar(label: str, time_s: float, expected_end_s: float, phase: str) -> str:
    """The bar's text: ``label [###...]  t / T s  phase`` (fraction clipped to [0, 1])."""
    fraction = time_s / expected_end_s if expected_end_s > 0.0 else 1.0
    fraction = min(max(fraction, 0.0), 1.0)
    filled = round(fraction * BAR_WIDTH_CHARS)
    bar = "#" * filled + "." * (BAR_WIDTH_CHARS - filled)
    # Pad the phase so that a shorter name overwrites a longer one on redraw.
    return f"{label} [{bar}] {time_s:5.2f} / {expected_end_s:.2f} s  {phase:<8}"
