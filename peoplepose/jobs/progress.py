"""A progress bar on stderr: frames done, frames per second, time left."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """Draws on a terminal only; silent when the stream is not a TTY or when ``quiet``."""

    def __init__(self, total: int, quiet: bool = False, stream: TextIO | None = None,
                 width: int = 30) -> None:
        self.stream = stream or sys.stderr
        self.enabled = not quiet and self.stream.isatty()
        self.total = max(total, 0)
        self.done = 0
        self.width = width
        self.started = time.monotonic()
        self._drawn = 0.0

    def update(self, frames: int) -> None:
        """Count ``frames`` more frames done."""
        self.done += frames
        now = time.monotonic()
        if self.enabled and (now - self._drawn > 0.2 or self.done >= self.total):
            self._drawn = now
            self.stream.write("\r" + self.line(now))
            self.stream.flush()

    def line(self, now: float) -> str:
        """The bar's text at time ``now``."""
        elapsed = max(now - self.started, 1e-9)
        rate = self.done / elapsed
        fraction = min(self.done / self.total, 1.0) if self.total else 1.0
        filled = int(fraction * self.width)
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        eta = "--:--" if left != left else f"{int(left) // 60:02d}:{int(left) % 60:02d}"
        bar = "#" * filled + "-" * (self.width - filled)
        return f"[{bar}] {self.done}/{self.total} frames  {rate:6.1f} fps  ETA {eta}"

    def close(self) -> None:
        """End the bar's line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
