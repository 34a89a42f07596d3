"""A small progress bar on stderr, shown only when stderr is a terminal (or when asked)."""
from __future__ import annotations

import sys
import time


class Progress:
    """Counts work units and redraws one line on stderr at most 10 times a second.

    Parameters
    ----------
    total : int
        Work units expected.
    desc : str
        Label in front of the bar.
    enabled : bool, optional
        Force on or off; default: on when stderr is a terminal.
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
        self.done += n
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < 0.1 and self.done < self.total:
            return
        self._last = now
        frac = min(self.done / self.total, 1.0)
        width = 30
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        self.stream.write(f"\r{self.desc} [{bar}] {100 * frac:5.1f}%  {now - self.t0:6.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
