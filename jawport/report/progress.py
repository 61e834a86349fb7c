"""Progress of the long report steps: a bar on a terminal, one plain line per step otherwise."""

from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 28


class Progress:
    """Counts ``total`` steps; ``start(label)`` announces a step, ``done()`` closes the run."""

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool = True):
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.count = 0
        self.current = ""
        self.began = time.perf_counter()
        self.on_terminal = bool(getattr(self.stream, "isatty", lambda: False)())

    def start(self, label: str) -> None:
        self.count += 1
        self.current = label
        if not self.enabled:
            return
        if self.on_terminal:
            self._bar(label)
        else:
            print(f"[{self.count}/{self.total}] {label}", file=self.stream, flush=True)

    def detail(self, label: str) -> None:
        """A sub-step of the current step (the bar's label on a terminal, an indented line otherwise)."""
        if not self.enabled:
            return
        if self.on_terminal:
            self._bar(f"{self.current}: {label}")
        else:
            print(f"      {label}", file=self.stream, flush=True)

    def done(self) -> None:
        if not self.enabled:
            return
        seconds = time.perf_counter() - self.began
        if self.on_terminal:
            self._bar(f"done in {seconds:.1f} s")
            print(file=self.stream, flush=True)
        else:
            print(f"report steps done in {seconds:.1f} s", file=self.stream, flush=True)

    def _bar(self, label: str) -> None:
        filled = round(BAR_WIDTH * max(self.count - 1, 0) / max(self.total, 1))
        if label.startswith("done"):
            filled = BAR_WIDTH
        bar = "#" * filled + "-" * (BAR_WIDTH - filled)
        elapsed = time.perf_counter() - self.began
        line = f"\r[{bar}] {min(self.count, self.total)}/{self.total} {elapsed:5.1f} s  {label}"
        self.stream.write(line[:110].ljust(110))
        self.stream.flush()
