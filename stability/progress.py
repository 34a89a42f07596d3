"""A small progress bar on stderr, shown only when stderr is a terminal (or when asked)."""
from __future__ import annotations

import sys
import time

#: Least time between two redraws [s]: smooth to the eye, negligible cost.
REDRAW_INTERVAL_S = 0.1
#: Characters of the bar itself, so label, bar and times fit in 80 columns.
BAR_WIDTH = 30


class Progress:
    """Counts work units and redraws one line on stderr at most 10 times a second.

    Parameters
    ----------
    total : int
        Work units expected (at least 1 is used).
    desc : str
        Label in front of the bar.
    enabled : bool, optional
        Force on or off; default: on when the stream is a terminal.
    stream : file-like, optional
        Where the bar is drawn (default ``sys.stderr``).
    """

    def __init__(self, total: int, desc: str, enabled: bool | None = None, stream=None):
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.enabled = bool(enabled)
        self.total = max(int(total), 1)
        self.desc = desc
        self.done = 0
        self.t0 = time.monotonic()
        self._last = 0.0

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units done and redraw the bar if 0.1 s have passed (or all is done).

        Parameters
        ----------
        n : int
            Units just finished [-].
        """
        self.done += n
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < REDRAW_INTERVAL_S and self.done < self.total:
            return
        self._last = now
        frac = min(self.done / self.total, 1.0)
        width = BAR_WIDTH
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        self.stream.write(f"\r{self.desc} [{bar}] {100 * frac:5.1f}%  {now - self.t0:6.1f} s")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line (if the bar is shown)."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
