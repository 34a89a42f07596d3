"""A small progress bar on stderr, shown only when stderr is a terminal (or when asked)."""
from __future__ import annotations

import sys
import time

__all__ = ["REDRAW_INTERVAL_S", "BAR_WIDTH", "Progress"]

#: Least time between two redraws [s]: smooth to the eye, negligible cost.
REDRAW_INTERVAL_S = 0.1
#: Characters of the bar itself, so label, bar, times and the time left fit in 100 columns.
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
        self.stream.write(f"\r{self.desc} [{bar}] {100 * frac:5.1f}%  {now - self.t0:6.1f} s"
                          f"{self.left_text(now)}")
        self.stream.flush()

    def time_left(self, now: float | None = None) -> float | None:
        """Estimated time left [s]: the elapsed time per unit done times the units to go.

        Parameters
        ----------
        now : float, optional
            The monotonic clock [s] (default: now).

        Returns
        -------
        float or None
            None before the first unit is done.
        """
        if self.done <= 0:
            return None
        now = time.monotonic() if now is None else now
        return max(0.0, (now - self.t0) / self.done * (self.total - self.done))

    def left_text(self, now: float | None = None) -> str:
        """", about 3.2 min left" (blank before the first unit and once all is done).

        Parameters
        ----------
        now : float, optional
            The monotonic clock [s] (default: now).

        Returns
        -------
        str
        """
        left = self.time_left(now)
        if left is None or self.done >= self.total:
            return " " * 20
        for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
            if left >= 2 * size:
                return f", about {left / size:.2g} {unit} left".ljust(20)
        return f", about {left:.0f} s left".ljust(20)

    def close(self) -> None:
        """End the bar's line (if the bar is shown)."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
