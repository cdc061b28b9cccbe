"""How a campaign shows that it is moving: a rich progress bar on a terminal, a plain line
now and then when the output goes to a file or a pipe, or nothing at all."""

from __future__ import annotations

import sys
import time
from typing import IO

from rich.console import Console
from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                           TimeElapsedColumn, TimeRemainingColumn)

from gisdsl.campaign.run import NoProgress, Tally
from gisdsl.campaign.store import Run


def _solved(tally: Tally, planners: tuple[str, ...]) -> str:
    return "  ".join(f"{p} {tally.solved.get(p, 0)}" for p in planners)


class BarProgress:
    """Runs done / total, solved so far per planner, elapsed time and ETA."""

    def __init__(self, planners: tuple[str, ...], console: Console | None = None,
                 doing: str = "planning", success: str = "solved"):
        self.planners = planners
        self.console = console or Console(file=sys.stderr)
        self.bar = Progress(
            TextColumn(doing, style="bold", markup=False), BarColumn(), MofNCompleteColumn(),
            TextColumn(f"{success}: {{task.fields[solved]}}", markup=False),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=self.console, transient=False, refresh_per_second=4)
        self.task = None

    def start(self, tally: Tally) -> None:
        self.bar.start()
        # Runs already stored count as done but not as progress, so the ETA reflects this
        # call's speed: rich estimates from the recent rate of `advance`.
        self.task = self.bar.add_task("runs", total=tally.total, completed=tally.done,
                                      solved=_solved(tally, self.planners))

    def advance(self, tally: Tally, run: Run) -> None:
        self.bar.update(self.task, completed=tally.done, solved=_solved(tally, self.planners))

    def stop(self, tally: Tally) -> None:
        self.bar.stop()


class LineProgress:
    """A plain line every `every` seconds (and one at the end), for logs and CI."""

    def __init__(self, planners: tuple[str, ...], stream: IO[str] | None = None,
                 every: float = 30.0, success: str = "solved"):
        self.planners = planners
        self.success = success
        self.stream = stream or sys.stderr
        self.every = every
        self._t0 = self._last = 0.0
        self._first = 0

    def _line(self, tally: Tally) -> None:
        elapsed = time.monotonic() - self._t0
        ran = tally.done - self._first
        left = tally.total - tally.done
        eta = f", ETA {_duration(elapsed / ran * left)}" if ran and left else ""
        pct = 100 * tally.done / tally.total if tally.total else 100.0
        print(f"[gisdsl] {tally.done}/{tally.total} runs ({pct:.0f} %), {self.success}: "
              f"{_solved(tally, self.planners)}{eta}", file=self.stream, flush=True)

    def start(self, tally: Tally) -> None:
        self._t0 = self._last = time.monotonic()
        self._first = tally.done
        if tally.done:
            print(f"[gisdsl] resuming: {tally.done} of {tally.total} runs already stored",
                  file=self.stream, flush=True)

    def advance(self, tally: Tally, run: Run) -> None:
        now = time.monotonic()
        if now - self._last >= self.every:
            self._last = now
            self._line(tally)

    def stop(self, tally: Tally) -> None:
        self._line(tally)


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m" if h else f"{m}m{s:02d}s" if m else f"{s}s"


def progress_for(planners: tuple[str, ...], enabled: bool = True, stream: IO[str] | None = None,
                 doing: str = "planning", success: str = "solved"):
    """A bar on a terminal, plain lines when piped, nothing when not `enabled`; `doing` and
    `success` name the work and the runs counted per planner (a simulation's completed)."""
    stream = stream or sys.stderr
    if not enabled:
        return NoProgress()
    if stream.isatty():
        return BarProgress(planners, Console(file=stream), doing, success)
    return LineProgress(planners, stream, success=success)
