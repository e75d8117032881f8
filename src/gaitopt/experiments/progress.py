"""A progress line on stderr: trials done, the best trial so far, rate and ETA.

"best trial" is the highest fitness of one search trial, stored ones included (a
resumed run starts from them): the quantity ``gaitopt status`` shows as "best
trial" and the closing table as "best trial", not the best individual's mean over
its re-evaluations (the table's "best ind. mean").

On a terminal the line is redrawn in place (at most ``redraw_s`` apart); into a
file or pipe a full line is written every ``log_s`` seconds, so CI logs stay short.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from gaitopt.experiments.engine import Listener, RunPlan
from gaitopt.experiments.records import TrialRecord
from gaitopt.experiments.schema import SEARCH


def format_duration(seconds: float) -> str:
    """``75`` -> ``1m15s``; ``4000`` -> ``1h06m``."""
    seconds = max(0, int(round(seconds)))
    if seconds < 60:
        return f"{seconds}s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"


class ProgressBar(Listener):
    """Reports an engine's progress.

    Args:
        label: what runs (a figure or configuration name).
        stream: where to write (stderr by default).
        redraw_s: least time between redraws on a terminal.
        log_s: time between lines when not writing to a terminal.
    """

    def __init__(
        self,
        label: str,
        stream: TextIO | None = None,
        *,
        redraw_s: float = 0.2,
        log_s: float = 10.0,
    ) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval_s = redraw_s if self.tty else log_s
        self.total = 0
        self.done = 0
        self.new = 0
        self.best: float | None = None
        self.best_run = ""
        self._start = time.monotonic()
        self._last = 0.0
        self._drawn = -1
        self._started = False

    def stored_best(self, plan: RunPlan, fitness: float) -> None:
        self._best(plan, fitness)

    def started(self, total: int, stored: int) -> None:
        self.total, self.done = total, stored
        self._started = True
        self._start = time.monotonic()
        if stored:
            self._write(f"[{self.label}] resuming: {stored} of {total} trials already stored")
        self._draw(force=True)

    def trial(self, plan: RunPlan, record: TrialRecord) -> None:
        self.done += 1
        self.new += 1
        if record.phase == SEARCH:
            self._best(plan, record.fitness)
        self._draw(force=self.done >= self.total)

    def _best(self, plan: RunPlan, fitness: float) -> None:
        if self.best is None or fitness > self.best:
            self.best, self.best_run = fitness, plan.run

    def finish(self) -> None:
        """End the line (call once after the engine returns); nothing if it never started.

        A command refused before its first trial (a changed configuration, a busy
        database) prints its error alone, no "0/0 trials" line.
        """
        if not self._started:
            return
        if self._drawn != self.done:
            self._draw(force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()

    def line(self) -> str:
        elapsed = time.monotonic() - self._start
        pct = 100.0 * self.done / self.total if self.total else 100.0
        parts = [f"[{self.label}] {self.done}/{self.total} trials ({pct:.1f}%)"]
        if self.best is not None:
            where = f" ({self.best_run})" if self.best_run != self.label else ""
            parts.append(f"best trial {self.best:.3f}{where}")
        if self.new and elapsed > 0:
            rate = self.new / elapsed
            parts.append(f"{rate:.1f} trials/s")
            parts.append(f"ETA {format_duration((self.total - self.done) / rate)}")
        return "  ".join(parts)

    def _draw(self, *, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last < self.interval_s:
            return
        self._last = now
        self._drawn = self.done
        if self.tty:
            self.stream.write("\r\x1b[K" + self.line())
            self.stream.flush()
        else:
            self._write(self.line())

    def _write(self, text: str) -> None:
        if self.tty:
            text = "\r\x1b[K" + text
        self.stream.write(text + "\n")
        self.stream.flush()
