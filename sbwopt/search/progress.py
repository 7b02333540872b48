"""A progress bar on the terminal for long searches (quiet when not a TTY)."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Count designs done out of a total and redraw one status line.

    Parameters
    ----------
    total : int
        Designs to evaluate in this run.
    stream : text stream, optional
        Where to draw (stderr by default); nothing is drawn unless it is a TTY
        or ``force`` is set.
    label : str
        Text in front of the bar.
    """

    def __init__(
        self,
        total: int,
        stream: TextIO | None = None,
        label: str = "designs",
        force: bool = False,
        min_interval_s: float = 0.2,
    ):
        self.total = max(int(total), 0)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = force or bool(getattr(self.stream, "isatty", lambda: False)())
        self.label = label
        self.done = 0
        self._t0 = time.perf_counter()
        self._last = 0.0
        self._min = min_interval_s

    def update(self, n: int) -> None:
        """Add ``n`` finished designs and redraw if due."""
        self.done += n
        now = time.perf_counter()
        if self.enabled and (now - self._last >= self._min or self.done >= self.total):
            self._last = now
            self._draw(now)

    def _draw(self, now: float) -> None:
        frac = self.done / self.total if self.total else 1.0
        width = 30
        bar = "#" * int(round(frac * width))
        elapsed = now - self._t0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        self.stream.write(
            f"\r{self.label} [{bar:<{width}}] {self.done}/{self.total} "
            f"{elapsed:5.1f} s, eta {eta:5.1f} s "
        )
        self.stream.flush()

    def close(self) -> None:
        """End the status line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
