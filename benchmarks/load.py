"""Load test: 200 small recordings in one run, and one recording of 20,000 frames.

Prints wall time, peak RSS (this process and its workers) and checks that the tables have
exactly the expected row counts. Usage: ``python benchmarks/load.py [--small N] [--frames N]``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import shutil
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from peoplepose.commands.verify import verify
from peoplepose.frame import CameraModel
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording
from peoplepose.synth.recording import DEPTH_TOPIC, FRAME_ID, INFO_TOPIC, RGB_TOPIC

SETTINGS = RunSettings(detectors=("ppm",))


class TreeRss:
    """Samples the resident memory of this process and its descendants; keeps the peaks."""

    def __init__(self, period_s: float = 0.2) -> None:
        self.peak_total_mb = 0.0
        self.peak_one_mb = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, args=(period_s,), daemon=True)
        self._thread.start()

    def _loop(self, period_s: float) -> None:
        while not self._stop.wait(period_s):
            sizes = [_rss_mb(pid) for pid in _tree(os.getpid())]
            self.peak_total_mb = max(self.peak_total_mb, sum(sizes))
            self.peak_one_mb = max(self.peak_one_mb, max(sizes, default=0.0))

    def stop(self) -> str:
        """End sampling; the peaks as text."""
        self._stop.set()
        self._thread.join()
        own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        return (
            f"peak RSS: main {own:.0f} MiB, largest process {self.peak_one_mb:.0f} MiB, "
            f"all processes {self.peak_total_mb:.0f} MiB"
        )


def _tree(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        current = todo.pop()
        out.append(current)
        for task in Path(f"/proc/{current}/task").glob("*/children"):
            with contextlib.suppress(OSError):
                todo += [int(c) for c in task.read_text().split()]
    return out


def _rss_mb(pid: int) -> float:
    with contextlib.suppress(OSError, ValueError, IndexError):
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


def long_recording(path: Path, frames: int, width: int = 80, height: int = 60) -> Path:
    """``frames`` RGB-D frames of one fixed tiny scene at 30 fps (a wall and a box)."""
    depth = np.full((height, width), 3000, np.uint16)
    depth[height // 4 : height, width // 3 : width // 2] = 1800
    rgb = np.zeros((height, width, 3), np.uint8)
    camera = CameraModel.kinect_default(width, height)
    with AtomicMcapWriter(path, Encoding.CDR) as writer:
        ids = {
            topic: writer.typed_channel(topic, kind)
            for topic, kind in ((INFO_TOPIC, CAMERA_INFO), (RGB_TOPIC, IMAGE), (DEPTH_TOPIC, IMAGE))
        }
        for i in range(frames):
            stamp = 1_700_000_000_000_000_000 + i * 33_333_333
            writer.write(
                ids[INFO_TOPIC], stamp, camera_info_message(pinhole_info(camera), stamp, FRAME_ID)
            )
            writer.write(ids[RGB_TOPIC], stamp, image_message(rgb, "rgb8", stamp, FRAME_ID))
            writer.write(ids[DEPTH_TOPIC], stamp, image_message(depth, "16UC1", stamp, FRAME_ID))
    return path


def check_rows(out: Path, stems: list[str], frames: int) -> None:
    """Every recording has ``frames`` frame rows; the summary one row per recording + ALL."""
    for stem in stems:
        rows = pq.read_metadata(out / "frames" / f"{stem}.parquet").num_rows
        assert rows == frames, (stem, rows, frames)
    summary = pq.read_table(out / "summary.parquet").to_pylist()
    assert sorted({r["recording"] for r in summary} - {"ALL"}) == sorted(stems)
    assert sum(r["frames"] for r in summary if r["recording"] != "ALL") == frames * len(stems)


def many_small(root: Path, count: int, jobs: int) -> None:
    """``count`` 160x120, 3-frame recordings in one run."""
    src = root / "small"
    src.mkdir()
    first = write_recording(src / "rec000.mcap", frames=3, width=160, height=120, seed=0)
    paths = [first] + [Path(shutil.copy(first, src / f"rec{i:03d}.mcap")) for i in range(1, count)]
    started, rss = time.perf_counter(), TreeRss()
    result = run(paths, root / "out_small", SETTINGS, jobs=jobs, quiet=True, report=False)
    took, memory = time.perf_counter() - started, rss.stop()
    assert result.failures == {}, result.failures
    check_rows(root / "out_small", [p.stem for p in paths], 3)
    for path in paths[:: max(1, count // 10)]:
        assert verify(path, root / "out_small" / path.name) == []
    print(f"{count} recordings x 3 frames: {took:.1f} s, {memory}")


def one_long(root: Path, frames: int, jobs: int) -> None:
    """One recording of ``frames`` 80x60 frames."""
    started = time.perf_counter()
    path = long_recording(root / "long.mcap", frames)
    made = time.perf_counter() - started
    started, rss = time.perf_counter(), TreeRss()
    result = run([path], root / "out_long", SETTINGS, jobs=jobs, quiet=True, report=False)
    took, memory = time.perf_counter() - started, rss.stop()
    assert result.failures == {}, result.failures
    check_rows(root / "out_long", ["long"], frames)
    assert verify(path, root / "out_long" / "long.mcap") == []
    size = path.stat().st_size / 2**20
    print(
        f"1 recording x {frames} frames ({size:.0f} MiB, written in {made:.1f} s): "
        f"{took:.1f} s, {memory}"
    )


def main() -> None:
    """Run both loads in a temporary folder."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--small", type=int, default=200)
    parser.add_argument("--frames", type=int, default=20_000)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        many_small(Path(tmp), args.small, args.jobs)
        one_long(Path(tmp), args.frames, args.jobs)


if __name__ == "__main__":
    main()
