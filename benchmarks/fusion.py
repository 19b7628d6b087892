"""Speed and F1 of fusion next to the base detectors run one after another, on one core."""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import time
from pathlib import Path

import cv2

from peoplepose.detectors.base import make_detector
from peoplepose.frame import Frame
from peoplepose.io.uc3m import read_frames, to_frame
from peoplepose.metrics.counts import Totals, score_frame
from peoplepose.metrics.truth import frame_truth

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "uc3m"
BASE = ("tabletop", "ppm", "hog", "face")


def _frames(folder: str) -> list[Frame]:
    return [to_frame(f, index=i) for i, f in enumerate(read_frames(DATA / folder))]


def _run(names: tuple[str, ...], frames: list[Frame]) -> tuple[float, dict[str, Totals]]:
    """Milliseconds per frame of the detectors together (caches cleared), and their totals."""
    detectors = [make_detector(n) for n in names]
    totals = {n: Totals() for n in names}
    start = time.perf_counter()
    for frame in frames:
        frame.cache.clear()
        for detector in detectors:
            out = detector.detect(frame)
            truth = frame_truth(frame)
            score = None if truth is None else score_frame(truth.positions, out.positions(), 0.5)
            totals[detector.name].add(score)
    return (time.perf_counter() - start) * 1000 / len(frames), totals


def main() -> None:
    """Print ms/frame, fps and F1 per set: fusion alone, and the base detectors in sequence."""
    cv2.setNumThreads(1)
    for folder in ("depth", "height"):
        frames = _frames(folder)
        for names in (("fusion",), BASE):
            ms = min(_run(names, frames)[0] for _ in range(3))
            _, totals = _run(names, frames)
            f1 = ", ".join(f"{n} {t.f1 or 0:.3f}" for n, t in totals.items())
            label = "+".join(names)
            print(f"{folder:6} {label:24} {ms:6.1f} ms/frame {1000 / ms:5.1f} fps  F1 {f1}")


if __name__ == "__main__":
    main()
