"""A small text progress bar fed by the C++ progress callbacks (``progress(fraction, stage)``).

On a terminal it redraws one line in place; elsewhere (pipes, CI logs, tests) it prints one line
per stage and its duration, so logs stay short. No dependency beyond the standard library.
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager


class ProgressBar:
    """Callable as a model's ``progress`` argument: returns True (go on) on every report."""

    def __init__(self, title: str = "", stream=None, enabled: bool = True, width: int = 30):
        self.title = title
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.width = width
        self.interactive = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self._stage = None
        self._stage_start = time.perf_counter()
        self._last_draw = 0.0

    def __call__(self, fraction: float, stage: str = "") -> bool:
        if not self.enabled:
            return True
        now = time.perf_counter()
        if stage != self._stage:
            self._finish_stage(now)
            self._stage, self._stage_start = stage, now
        if self.interactive and (now - self._last_draw > 0.1 or fraction >= 1.0):
            f = min(max(float(fraction), 0.0), 1.0)
            filled = int(round(f * self.width))
            label = f"{self.title}: {stage}" if self.title else stage
            self.stream.write(f"\r  [{'#' * filled}{'.' * (self.width - filled)}] {f * 100:5.1f}%  {label[:60]:<60}")
            self.stream.flush()
            self._last_draw = now
        return True

    def _finish_stage(self, now: float):
        if self._stage is None:
            return
        label = f"{self.title}: {self._stage}" if self.title else self._stage
        if self.interactive:
            self.stream.write("\r" + " " * (self.width + 72) + "\r")
        self.stream.write(f"  {label} ({now - self._stage_start:.1f} s)\n")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self._finish_stage(time.perf_counter())
            self._stage = None


@contextmanager
def step(title: str, enabled: bool = True, stream=None):
    """A progress bar for one step; yields the callable and closes it (printing the time)."""
    bar = ProgressBar(title, stream=stream, enabled=enabled)
    try:
        yield bar
    finally:
        bar.close()


class CountBar:
    """Progress over a count of items (a study's variants) with the elapsed time and an ETA.

    The ETA is the mean time per finished item times the items left, divided by nothing else:
    with N workers the mean already reflects N at once. On a terminal it redraws one line; in logs
    it prints a line at most every ``log_every`` seconds and at the end.
    """

    def __init__(self, total: int, title: str = "variants", stream=None, enabled: bool = True,
                 width: int = 30, log_every: float = 10.0, clock=time.perf_counter):
        self.total, self.title, self.width, self.log_every, self.clock = total, title, width, log_every, clock
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.interactive = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.done = self.failed = 0
        self.start = clock()
        self._last_log = None

    def eta(self):
        """Seconds left (None before the first item finishes)."""
        if self.done == 0:
            return None
        return (self.clock() - self.start) / self.done * (self.total - self.done)

    def line(self) -> str:
        f = self.done / self.total if self.total else 1.0
        filled = int(round(f * self.width))
        eta = self.eta()
        failed = f", {self.failed} failed" if self.failed else ""
        eta_text = "ETA --" if eta is None else ("done" if self.done >= self.total else f"ETA {_duration(eta)}")
        return (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} {self.title}{failed}, "
                f"{_duration(self.clock() - self.start)} elapsed, {eta_text}")

    def update(self, failed: bool = False):
        self.done += 1
        self.failed += bool(failed)
        if not self.enabled:
            return
        now = self.clock()
        if self.interactive:
            self.stream.write("\r  " + self.line())
        elif self._last_log is None or now - self._last_log >= self.log_every or self.done >= self.total:
            self.stream.write("  " + self.line() + "\n")
            self._last_log = now
        self.stream.flush()

    def close(self):
        if self.enabled and self.interactive:
            self.stream.write("\n")
            self.stream.flush()


def _duration(seconds: float) -> str:
    seconds = max(0.0, float(seconds))
    if seconds < 60:
        return f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
    return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
