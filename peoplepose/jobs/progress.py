"""Progress over all frames of a run: a bar on stderr, fed by small files the workers write.

Each running unit writes its frames done to ``<part dir>/<tag>.progress`` (at most every
``REPORT_EVERY_S`` seconds); the run's process sums them in a thread. Files work the same for
every backend whose workers share the output folder, as the dask and ray backends need anyway.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from pathlib import Path
from typing import TextIO

REPORT_EVERY_S = 0.2
PROGRESS_SUFFIX = ".progress"


class ProgressBar:
    """Draws on a terminal only; silent when the stream is not a TTY or when ``quiet``."""

    def __init__(
        self, total: int, quiet: bool = False, stream: TextIO | None = None, width: int = 30
    ) -> None:
        self.stream = stream or sys.stderr
        self.enabled = not quiet and self.stream.isatty()
        self.total = max(total, 0)
        self.done = 0
        self.width = width
        self.started = time.monotonic()
        self._drawn = 0.0

    def update(self, frames: int) -> None:
        """Count ``frames`` more frames done."""
        self.set(self.done + frames)

    def set(self, done: int) -> None:
        """Set the frames done so far."""
        self.done = done
        now = time.monotonic()
        if self.enabled and (now - self._drawn > REPORT_EVERY_S or self.done >= self.total):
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


class ProgressFile:
    """Worker side: the frames done of one unit, kept in a small file (written on creation)."""

    def __init__(self, path: Path, every_s: float = REPORT_EVERY_S) -> None:
        self.path = path
        self.every_s = every_s
        self.done = 0
        self._written = 0.0
        self._tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        self.write()

    def __call__(self, frames: int) -> None:
        """Count ``frames`` more frames done; the file follows at most every ``every_s``."""
        self.done += frames
        if time.monotonic() - self._written >= self.every_s:
            self.write()

    def write(self) -> None:
        """Write the count now (temporary file + rename, so readers never see half)."""
        self._written = time.monotonic()
        self._tmp.write_text(str(self.done))
        self._tmp.replace(self.path)


def read_progress(path: Path) -> int:
    """The count in a progress file, 0 when it is not there (yet)."""
    with contextlib.suppress(OSError, ValueError):
        return int(path.read_text())
    return 0


class ProgressWatcher:
    """Main side: a thread that sums the progress files of the running units into the bar."""

    def __init__(self, bar: ProgressBar, files: dict[str, Path], every_s: float = REPORT_EVERY_S):
        self.bar = bar
        self.files = files
        self.every_s = every_s
        self._finished: dict[str, int] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="progress", daemon=True)

    def finished(self, key: str, frames: int) -> None:
        """A unit is done with exactly ``frames`` frames."""
        with self._lock:
            self._finished[key] = frames
        self.poll()

    def poll(self) -> None:
        """Redraw the bar from the finished units and the files of the running ones."""
        if not self.bar.enabled:
            return
        with self._lock:
            done = sum(self._finished.values())
            done += sum(read_progress(p) for k, p in self.files.items() if k not in self._finished)
            self.bar.set(done)

    def _loop(self) -> None:
        while not self._stop.wait(self.every_s):
            self.poll()

    def __enter__(self) -> ProgressWatcher:
        if self.bar.enabled:
            self._thread.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        self.bar.close()
