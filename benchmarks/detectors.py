"""Frames per second of each detector on the real 640x480 UC3M frames, on one core.

Each run gives every detector fresh frames (nothing cached); the figure is the median over
runs of frames / total time, next to a plain reprojection (Frame.points) timed the same way.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402

from peoplepose.detectors import available_detectors, make_detector  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.io.uc3m import Uc3mFrame, read_frames, to_frame  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "uc3m"
TARGETS = {"multimask": 200.0, "ppm": 100.0, "tabletop": 60.0, "face": 30.0, "hog": 15.0}


def fps(raw: list[Uc3mFrame], work: Callable[[Frame], object], runs: int) -> float:
    """Median over runs of frames per second of ``work`` on fresh frames."""
    rates = []
    for _ in range(runs):
        frames = [to_frame(f, index=i) for i, f in enumerate(raw)]
        start = time.perf_counter()
        for frame in frames:
            work(frame)
        rates.append(len(frames) / (time.perf_counter() - start))
    return statistics.median(rates)


def main() -> int:
    """Print frames per second per detector and of a plain reprojection."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    raw = [f for folder in ("depth", "height") for f in read_frames(DATA / folder)]
    raw = [f for f in raw if f.rgb is not None and f.labels is not None]
    print(f"{len(raw)} frames 640x480, {args.runs} runs, single-threaded")
    print(f"{'reprojection':<12} {fps(raw, Frame.points, args.runs):8.1f} fps")
    for name in available_detectors():
        if name not in TARGETS:
            continue
        detector = make_detector(name)
        rate = fps(raw, detector.detect, args.runs)
        verdict = "ok" if rate >= TARGETS[name] else "below target"
        print(f"{name:<12} {rate:8.1f} fps  (target {TARGETS[name]:.0f}: {verdict})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
