"""Frames per second of each detector on the real 640x480 UC3M frames, on one core.

Each run gives every detector fresh frames (nothing cached); the figure is the median over
runs of frames / total time, next to a plain reprojection (Frame.points) timed the same way.
``--accuracy`` prints hits / false alarms / misses per detector (peoplepose.metrics, gate
0.5 m) on the 28 real frames and on frames of every synthetic scene preset; ``--profile NAME``
prints the cProfile top entries of one detector over the real frames.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Iterable  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402

from peoplepose.detectors import make_detector  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.io.importers.uc3m import Uc3mFrame, read_frames, to_frame  # noqa: E402
from peoplepose.metrics.counts import score_frame  # noqa: E402
from peoplepose.metrics.truth import frame_truth  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "uc3m"
TARGETS = {"multimask": 200.0, "ppm": 100.0, "tabletop": 60.0, "face": 30.0, "hog": 15.0}
PRESETS = ("lab", "living_room", "low_robot", "crowd", "empty", "partial")
GATE_M = 0.5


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


def counts(frames: Iterable[Frame], name: str) -> tuple[int, int, int, int]:
    """(hits, false alarms, misses, detections on unscored frames) of a detector."""
    detector = make_detector(name)
    tp = fp = fn = extra = 0
    for frame in frames:
        result = detector.detect(frame)
        truth = frame_truth(frame)
        if not result.available:
            continue
        if truth is None:
            extra += len(result)
            continue
        score = score_frame(truth.positions, result.positions().reshape(-1, 3), GATE_M)
        tp, fp, fn = tp + score.tp, fp + score.fp, fn + score.fn
    return tp, fp, fn, extra


def synth_frames(scene: str, frames: int, spacing: int) -> list[Frame]:
    """Frames 0, spacing, 2*spacing, ... of a synthetic preset at 640x480 (seed 0)."""
    from peoplepose.synth import synth_frame

    return [synth_frame(scene, 0, i * spacing) for i in range(frames)]


def accuracy(real: list[Frame], names: list[str], frames: int, spacing: int) -> None:
    """Print hits / false alarms / misses per detector on real and synthetic frames."""
    sets = {"uc3m": real} | {scene: synth_frames(scene, frames, spacing) for scene in PRESETS}
    print(f"\naccuracy (gate {GATE_M} m): hits / false alarms / misses")
    print(f"{'set':<12} {'people':>6}  " + "  ".join(f"{n:>14}" for n in names))
    for label, frame_set in sets.items():
        people = sum(len(t.positions) for f in frame_set if (t := frame_truth(f)) is not None)
        cells = []
        for name in names:
            tp, fp, fn, extra = counts((clone(f) for f in frame_set), name)
            cells.append(f"{tp:>4}/{fp:>3}/{fn:>3}" + (f"+{extra}" if extra else "  "))
        print(f"{label:<12} {people:>6}  " + "  ".join(f"{c:>14}" for c in cells))
    print("(+n: detections on real frames without a mask, not scored)")


def clone(frame: Frame) -> Frame:
    """The frame with an empty cache (each detector computes its geometry afresh)."""
    return Frame(
        frame.rgb,
        frame.depth,
        frame.camera,
        frame.labels,
        frame.stamp_ns,
        frame.frame_id,
        frame.index,
        frame.ground_truth,
    )


def profile(raw: list[Uc3mFrame], name: str, top: int) -> None:
    """Print the cProfile top entries (cumulative) of one detector over the real frames."""
    detector = make_detector(name)
    frames = [to_frame(f, index=i) for i, f in enumerate(raw)]
    profiler = cProfile.Profile()
    profiler.enable()
    for frame in frames:
        detector.detect(frame)
    profiler.disable()
    pstats.Stats(profiler).sort_stats("tottime").print_stats(top)


def main() -> int:
    """Print frames per second per detector and of a plain reprojection."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--only", nargs="*", default=list(TARGETS), help="detectors to time")
    parser.add_argument("--accuracy", action="store_true", help="also print hits / FA / misses")
    parser.add_argument("--synth-frames", type=int, default=10, help="frames per preset")
    parser.add_argument("--synth-spacing", type=int, default=15, help="frame index step")
    parser.add_argument("--profile", metavar="NAME", help="cProfile one detector instead")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    every = [f for folder in ("depth", "height") for f in read_frames(DATA / folder)]
    raw = [f for f in every if f.rgb is not None and f.labels is not None]
    if args.profile:
        profile(raw, args.profile, 25)
        return 0
    if args.runs > 0:
        print(f"{len(raw)} frames 640x480, {args.runs} runs, single-threaded")
        print(f"{'reprojection':<12} {fps(raw, Frame.points, args.runs):8.1f} fps")
        for name in args.only:
            rate = fps(raw, make_detector(name).detect, args.runs)
            verdict = "ok" if rate >= TARGETS[name] else "below target"
            print(f"{name:<12} {rate:8.1f} fps  (target {TARGETS[name]:.0f}: {verdict})")
    if args.accuracy:
        real = [to_frame(f, index=i) for i, f in enumerate(every)]
        accuracy(real, list(TARGETS), args.synth_frames, args.synth_spacing)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
