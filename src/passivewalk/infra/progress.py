"""Rate-limited progress reports of a long job: points done, rate, time left.

A :class:`Progress` counts finished points of a job whose number of points is
known, and reports a one-line summary through a callable (for example a
logger's ``info``):

    progress col=3: 12/41 points (29 %), 1.93 points/s, 6.2 s elapsed, about 15 s left

Reports are rate-limited: :meth:`Progress.advance` reports only if ``interval``
seconds have passed since the last report; with ``heartbeat=True`` a daemon
thread also reports when no point finishes for ``interval`` seconds, so a job's
log shows progress at least every ``interval`` seconds while it runs.  When the
last point is done (or on :meth:`Progress.finish`), a final line is reported
and the heartbeat stops.  Rate = points done / elapsed time since the start;
time left = points left / rate (unknown before the first point).  Thread-safe:
points may finish in several threads.

For code that must not pass a reporter down its call chain, :func:`track`
starts one and makes it the *current* reporter of the process (one at a time:
starting another finishes the previous one), and :func:`tick` advances the
current reporter (a no-op when there is none or it has finished).

Times are wall-clock seconds (``time.monotonic`` by default).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from typing import Callable

__all__ = ["DEFAULT_INTERVAL", "Progress", "track", "tick", "current", "format_seconds"]

#: Default seconds between reports: half of the 10 s within which a job's log
#: must show progress, so that a busy machine's delays cannot push a gap past 10 s.
DEFAULT_INTERVAL = 5.0

Report = Callable[[str], object]


def format_seconds(seconds: float) -> str:
    """A duration for humans: ``"42 s"``, ``"3 min 5 s"``, ``"2 h 7 min"``."""
    if not math.isfinite(seconds):
        return "unknown"
    s = max(0, int(round(seconds)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60} s"
    return f"{s // 3600} h {s % 3600 // 60} min"


class Progress:
    """Progress of a job of ``total`` points, reported through ``report``.

    Parameters
    ----------
    total:
        number of points of the job (>= 0).
    report:
        called with each one-line message; a :class:`logging.Logger` is accepted
        (its ``info`` is used).
    interval:
        seconds between reports (> 0).
    label:
        what the points belong to, shown in each message.
    heartbeat:
        also report from a daemon thread when no point finished for ``interval``
        seconds (started by :meth:`start`).
    clock:
        monotonic clock in seconds (for tests).
    """

    def __init__(self, total: int, report: Report | logging.Logger, *,
                 interval: float = DEFAULT_INTERVAL, label: str = "", heartbeat: bool = False,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if int(total) < 0:
            raise ValueError(f"total must be >= 0, got {total}")
        if not interval > 0:
            raise ValueError(f"interval must be > 0, got {interval}")
        self.total = int(total)
        self.report: Report = report.info if isinstance(report, logging.Logger) else report
        self.interval = float(interval)
        self.label = label
        self.heartbeat = heartbeat
        self.clock = clock
        self.done = 0
        self.reports = 0
        self.finished = False
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._t0 = self._last = clock()

    # -- counting -----------------------------------------------------------------------

    def start(self) -> "Progress":
        """Start the clock (and the heartbeat thread, if asked for); returns self."""
        with self._lock:
            self._t0 = self._last = self.clock()
        if self.heartbeat and self._thread is None and not self.finished:
            self._thread = threading.Thread(target=self._beat, name="progress", daemon=True)
            self._thread.start()
        return self

    def advance(self, n: int = 1) -> None:
        """``n`` more points are done; report if ``interval`` has passed, or the
        final line if this was the last point."""
        with self._lock:
            if self.finished:
                return
            self.done += int(n)
            now = self.clock()
            last_point = self.total and self.done >= self.total
            if not last_point and now - self._last < self.interval:
                return
            msg = self._message(now, final=bool(last_point))
            self._last = now
            self.reports += 1
            if last_point:
                self.finished = True
        self.report(msg)
        if last_point:
            self._stop.set()

    def finish(self) -> None:
        """Report the final line (once) and stop the heartbeat."""
        with self._lock:
            if self.finished:
                return
            self.finished = True
            msg = self._message(self.clock(), final=True)
            self.reports += 1
        self._stop.set()
        self.report(msg)

    def __enter__(self) -> "Progress":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.finish()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)

    # -- numbers and messages -----------------------------------------------------------

    def rate(self, now: float | None = None) -> float:
        """Points per second since the start (0 before the first point)."""
        elapsed = (self.clock() if now is None else now) - self._t0
        return self.done / elapsed if elapsed > 0 and self.done else 0.0

    def remaining(self, now: float | None = None) -> float:
        """Estimated seconds left (inf before the first point, 0 when done)."""
        left = max(0, self.total - self.done)
        if left == 0:
            return 0.0
        r = self.rate(now)
        return left / r if r > 0 else math.inf

    def _message(self, now: float, *, final: bool = False) -> str:
        elapsed = now - self._t0
        head = f"progress {self.label}: " if self.label else "progress: "
        pct = f" ({100.0 * self.done / self.total:.0f} %)" if self.total else ""
        rate = self.rate(now)
        text = (f"{head}{self.done}/{self.total} points{pct}, {rate:.3g} points/s, "
                f"{format_seconds(elapsed)} elapsed")
        if final:
            return text + ", done"
        return text + f", about {format_seconds(self.remaining(now))} left"

    def message(self) -> str:
        """The current one-line summary (not reported)."""
        with self._lock:
            return self._message(self.clock(), final=self.finished)

    def _beat(self) -> None:
        while True:
            with self._lock:
                due = self._last + self.interval
            wait = due - self.clock()
            if self._stop.wait(timeout=max(wait, 0.0)):
                return
            with self._lock:
                if self.finished:
                    return
                now = self.clock()
                if now - self._last < self.interval:
                    continue
                msg = self._message(now)
                self._last = now
                self.reports += 1
            self.report(msg)


_current: Progress | None = None
_current_lock = threading.Lock()


def track(total: int, report: Report | logging.Logger, *, interval: float = DEFAULT_INTERVAL,
          label: str = "", heartbeat: bool = True) -> Progress:
    """Start a :class:`Progress` (with heartbeat by default) and make it the
    current reporter of the process, finishing the previous one; returns it."""
    global _current
    p = Progress(total, report, interval=interval, label=label, heartbeat=heartbeat)
    with _current_lock:
        old, _current = _current, p
    if old is not None:
        old.finish()
    if p.total == 0:
        p.finished = True
        return p
    return p.start()


def tick(n: int = 1) -> None:
    """Advance the current reporter by ``n`` points (no-op if there is none)."""
    p = _current
    if p is not None:
        p.advance(n)


def current() -> Progress | None:
    """The current reporter (set by :func:`track`), finished or not; or None."""
    return _current
