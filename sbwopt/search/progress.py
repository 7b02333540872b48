"""Progress of a long search: a bar on a terminal, plain timed lines elsewhere.

On a terminal the count, rate and time left are drawn as one status line by
tqdm.  When the stream is not a terminal (a log file, a CI job, a pipe) a plain
line is written at least every ``interval_s`` seconds, and once at the end::

    [12:01:05] 312/1439 designs (21.7 %), 10.4 designs/s, about 1 min 48 s left

The count moves as units of work finish: a spring/brake group adds its number
of designs when it ends (:meth:`Progress.update`), and an evaluation that
reports designs while its group still runs (:meth:`Progress.advance`, a chunk
of motors at a time) moves it sooner, without counting them twice when the
group ends.  A heartbeat thread keeps the lines coming while a long group is
still running, so a log never falls silent for longer than the interval.  A quiet progress (``quiet=True``, or no stream) writes nothing.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any, TextIO

__all__ = ["Progress", "format_duration", "LOG_INTERVAL_S"]

#: seconds between two plain progress lines when the stream is not a terminal
LOG_INTERVAL_S = 10.0
#: seconds between the heartbeat's checks (a line is written only when one is due)
_HEARTBEAT_S = 1.0


def format_duration(seconds: float) -> str:
    """A duration as people say it: ``"48 s"``, ``"1 min 48 s"``, ``"2 h 5 min"``.

    Parameters
    ----------
    seconds : float
        The duration, s (rounded to whole seconds; negative values count as 0).
    """
    if not math.isfinite(seconds):
        return "an unknown time"
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return f"{s} s"
    m, s = divmod(s, 60)
    if m < 60:
        return f"{m} min {s} s" if s else f"{m} min"
    h, m = divmod(m, 60)
    return f"{h} h {m} min" if m else f"{h} h"


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


class Progress:
    """Count units done out of a total and show it on ``stream``.

    Parameters
    ----------
    total : int
        Units (designs, trials) to do in this run.
    stream : text stream, optional
        Where to write; None writes nothing.
    label : str
        What a unit is called, plural (``"designs"``).
    quiet : bool
        Write nothing.
    force : bool
        Draw the terminal bar even if ``stream`` is not a terminal.
    interval_s : float
        Seconds between two plain lines when ``stream`` is not a terminal.
    clock : callable, optional
        Seconds of a monotonic clock (default :func:`time.monotonic`); a test
        may pass a fake one.
    stamp : callable, optional
        The wall-clock time at the start of a plain line (default ``HH:MM:SS``
        of the local time).
    heartbeat : bool, optional
        Run a thread that writes a due line even while no unit finishes
        (default: when something is written and the clock is the real one).
    """

    def __init__(
        self,
        total: int,
        stream: TextIO | None = None,
        label: str = "designs",
        *,
        quiet: bool = False,
        force: bool = False,
        interval_s: float = LOG_INTERVAL_S,
        clock: Callable[[], float] | None = None,
        stamp: Callable[[], str] | None = None,
        heartbeat: bool | None = None,
    ):
        self.total = max(int(total), 0)
        self.stream = stream
        self.label = label
        self.done = 0
        self._ahead = 0  # units advance() counted before their group's update()
        self._clock = clock if clock is not None else time.monotonic
        self._stamp = stamp if stamp is not None else (lambda: time.strftime("%H:%M:%S"))
        self._interval = float(interval_s)
        self._lock = threading.Lock()
        self._t0 = self._clock()
        self._last_line = self._t0
        self._closed = False
        self._bar: Any = None
        if quiet or stream is None or self.total == 0:
            self.mode = "off"
        elif force or _is_terminal(stream):
            self.mode = "bar"
            self._bar = self._make_bar(stream)
        else:
            self.mode = "lines"
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if heartbeat is None:
            heartbeat = self.mode != "off" and clock is None
        if heartbeat and self.mode != "off":
            self._thread = threading.Thread(target=self._beat, daemon=True, name="sbwopt-progress")
            self._thread.start()

    @property
    def enabled(self) -> bool:
        """Whether anything is written."""
        return self.mode != "off"

    def _make_bar(self, stream: TextIO) -> Any:
        from tqdm import tqdm  # type: ignore[import-untyped]  # tqdm ships no type information

        return tqdm(
            total=self.total,
            file=stream,
            unit=self.label[:-1] if self.label.endswith("s") else self.label,
            dynamic_ncols=True,
            mininterval=0.2,
            smoothing=0.1,
            leave=True,
        )

    def update(self, n: int) -> None:
        """Add ``n`` finished units (one unit of work, e.g. a group) and show the count if due.

        Units this work already reported through :meth:`advance` are not
        counted again.
        """
        with self._lock:
            n = int(n)
            early = min(self._ahead, max(n, 0))
            self._ahead -= early
            self._add(n - early)

    def advance(self, n: int) -> None:
        """Add ``n`` units finished inside a unit of work that is still running.

        The group's :meth:`update` later counts only what it did not report
        here, so a group that reports its designs in chunks moves the count
        as they finish and ends at the same total.
        """
        with self._lock:
            n = max(int(n), 0)
            self._ahead += n
            self._add(n)

    def _add(self, n: int) -> None:
        """Count ``n`` units and show them (the lock held)."""
        if n <= 0:
            return
        self.done += n
        if self.mode == "bar":
            self._bar.update(n)
        elif self.mode == "lines" and self._clock() - self._last_line >= self._interval:
            self._write_line()

    def poll(self) -> None:
        """Write a line if one is due though no unit finished (what the heartbeat calls)."""
        with self._lock:
            if self._closed:
                return
            if self.mode == "bar":
                self._bar.refresh()
            elif self.mode == "lines" and self._clock() - self._last_line >= self._interval:
                self._write_line()

    def line(self) -> str:
        """The plain progress line for the count so far (without a line end)."""
        elapsed = self._clock() - self._t0
        pct = 100.0 * self.done / self.total if self.total else 100.0
        head = f"[{self._stamp()}] {self.done}/{self.total} {self.label} ({pct:.1f} %)"
        if self.done >= self.total:
            return f"{head}, done in {format_duration(elapsed)}"
        if self.done == 0 or elapsed <= 0:
            return f"{head}, {format_duration(elapsed)} so far, rate not known yet"
        rate = self.done / elapsed
        left = (self.total - self.done) / rate
        when = "less than 1 s" if left < 0.5 else f"about {format_duration(left)}"
        return f"{head}, {_rate(rate)} {self.label}/s, {when} left"

    def _write_line(self) -> None:
        assert self.stream is not None
        self._last_line = self._clock()
        try:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
        except (OSError, ValueError):
            self.mode = "off"  # a closed or broken stream: the search goes on without it

    def _beat(self) -> None:
        while not self._stop.wait(_HEARTBEAT_S):
            self.poll()

    def close(self) -> None:
        """Stop the heartbeat and write the last count (plain lines: only when all are done)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self._lock:
            if self._closed:
                return
            self._closed = True
            if self.mode == "bar":
                self._bar.close()
            elif self.mode == "lines" and self.done >= self.total:
                self._write_line()  # a run that failed part-way ends with its error alone

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _rate(per_s: float) -> str:
    """A rate with three significant digits, no exponent for everyday values."""
    if per_s >= 100:
        return f"{per_s:.0f}"
    if per_s >= 10:
        return f"{per_s:.1f}"
    if per_s >= 1:
        return f"{per_s:.2f}"
    return f"{per_s:.2g}"
