"""A plain-text progress line on stderr: done / failed / remaining and the time left.

On a terminal the line is redrawn in place (carriage return), at most every ``interval_tty``
seconds; elsewhere (CI logs, pipes) a full line is printed every ``interval_log`` seconds,
so logs stay short. No dependency: tqdm would add little for one counter line.
The time left is the remaining count divided by the rate of this run (samples computed
since it started), which already reflects the number of workers.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import TextIO


@dataclass(frozen=True)
class Counts:
    total: int
    reused: int = 0   # found in the store, not computed
    done: int = 0     # computed by this run
    failed: int = 0

    @property
    def remaining(self) -> int:
        return self.total - self.reused - self.done - self.failed


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


def render(counts: Counts, elapsed: float, width: int = 20) -> str:
    finished = counts.reused + counts.done + counts.failed
    filled = width * finished // counts.total if counts.total else width
    bar = "#" * filled + "." * (width - filled)
    text = (f"sweep [{bar}] {counts.reused + counts.done}/{counts.total} done"
            f"{f' ({counts.reused} reused)' if counts.reused else ''}, {counts.failed} failed, "
            f"{counts.remaining} remaining, {_clock(elapsed)} elapsed")
    if counts.remaining and counts.done + counts.failed:
        rate = (counts.done + counts.failed) / max(elapsed, 1e-9)
        text += f", ~{_clock(counts.remaining / rate)} left"
    return text


class ProgressLine:
    """Prints :func:`render` of the counts it is given; owns only its timing state."""

    def __init__(self, stream: TextIO | None = None, interval_tty: float = 0.2,
                 interval_log: float = 10.0, enabled: bool = True):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval_tty if self.tty else interval_log
        self.enabled = enabled
        self.start = time.monotonic()
        self.last = -float("inf")
        self.width = 0

    def show(self, counts: Counts, force: bool = False) -> None:
        now = time.monotonic()
        if not self.enabled or (not force and now - self.last < self.interval):
            return
        self.last = now
        text = render(counts, now - self.start)
        if self.tty:
            self.stream.write("\r" + text.ljust(self.width))
            self.width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self, counts: Counts) -> None:
        self.show(counts, force=True)
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
