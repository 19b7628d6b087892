"""Speed and accuracy of fusion next to the base detectors, on one core.

Speed: ms/frame of fusion alone and of the four base detectors run one after another on the
real 640x480 uc3m frames (caches cleared, so the floor fit is included). ``--profile`` prints
fusion's top cProfile entries. ``--accuracy`` prints F1 (TP/FP/FN) per real set, scored as
independent stills (fusion is reset before each frame), and per synthetic preset, scored as
sequences, for fusion and every single base detector, with the official scoring at 0.5 m.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402
from collections.abc import Iterable  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402

from peoplepose.detectors.base import make_detector  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.io.uc3m import read_frames, to_frame  # noqa: E402
from peoplepose.metrics.counts import Totals, score_frame  # noqa: E402
from peoplepose.metrics.truth import frame_truth  # noqa: E402
from peoplepose.synth import SCENES, render_frames  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "uc3m"
BASE = ("tabletop", "ppm", "hog", "face")
GATE_M = 0.5


def real_frames(folder: str) -> list[Frame]:
    """The frames of one uc3m folder (``depth`` or ``height``)."""
    return [to_frame(f, index=i) for i, f in enumerate(read_frames(DATA / folder))]


def synth_frames(scene: str, frames: int, seed: int, fps: float) -> list[Frame]:
    """A rendered synthetic sequence of one preset, with ground truth."""
    return [f.to_frame() for f in render_frames(scene, frames, seed, fps)]


def score(name: str, frames: Iterable[Frame], stills: bool) -> Totals:
    """Totals of one detector over frames; ``stills`` resets it before every frame."""
    detector = make_detector(name)
    totals = Totals()
    for frame in frames:
        frame.cache.clear()
        reset = getattr(detector, "reset", None)
        if stills and reset is not None:
            reset()
        out = detector.detect(frame)
        truth = frame_truth(frame)
        totals.add(None if truth is None else score_frame(truth.positions, out.positions(), GATE_M))
    return totals


def _cell(t: Totals) -> str:
    return f"{t.f1 or 0:.3f} ({t.tp}/{t.fp}/{t.fn})"


def _row(label: str, totals: dict[str, Totals]) -> None:
    cells = "  ".join(f"{_cell(t):>20}" for t in totals.values())
    print(f"| {label:12} | {cells}")


def accuracy(frames: int, seed: int, fps: float) -> None:
    """Print the F1 (TP/FP/FN) tables: real sets as stills, synthetic presets as sequences."""
    names = ("fusion", *BASE)
    print("| set          | " + "  ".join(f"{n:>20}" for n in names))
    for folder in ("depth", "height"):
        data = real_frames(folder)
        _row(folder, {n: score(n, data, stills=True) for n in names})
    union = {n: Totals() for n in names}
    for scene in SCENES:
        data = synth_frames(scene, frames, seed, fps)
        totals = {n: score(n, data, stills=False) for n in names}
        for n, t in totals.items():
            union[n].merge(t)
        _row(scene, totals)
    _row("synth union", union)


def _run(names: tuple[str, ...], frames: list[Frame]) -> float:
    """Milliseconds per frame of the detectors together, caches cleared before each frame."""
    detectors = [make_detector(n) for n in names]
    start = time.perf_counter()
    for frame in frames:
        frame.cache.clear()
        for detector in detectors:
            detector.detect(frame)
    return (time.perf_counter() - start) * 1000 / len(frames)


def speed(runs: int) -> None:
    """Print ms/frame and fps per real set: fusion alone, and the base detectors in sequence."""
    for folder in ("depth", "height"):
        frames = real_frames(folder)
        for names in (("fusion",), BASE):
            ms = min(_run(names, frames) for _ in range(runs))
            label = "+".join(names)
            print(f"{folder:6} {label:24} {ms:6.1f} ms/frame {1000 / ms:5.1f} fps")


def profile(top: int) -> None:
    """Print fusion's top cProfile entries (cumulative) over both real sets, three passes."""
    frames = real_frames("depth") + real_frames("height")
    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(3):
        _run(("fusion",), frames)
    profiler.disable()
    pstats.Stats(profiler).sort_stats("tottime").print_stats(top)


def main() -> int:
    """Speed by default; ``--accuracy`` and ``--profile`` add their tables."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=3, help="speed runs (the best is kept)")
    parser.add_argument("--accuracy", action="store_true", help="print the F1 tables")
    parser.add_argument("--profile", type=int, default=0, help="print this many cProfile rows")
    parser.add_argument("--frames", type=int, default=24, help="frames per synthetic preset")
    parser.add_argument("--seed", type=int, default=0, help="seed of the synthetic scenes")
    parser.add_argument("--fps", type=float, default=10.0, help="frame rate of the synthetic ones")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    speed(args.runs)
    if args.accuracy:
        accuracy(args.frames, args.seed, args.fps)
    if args.profile:
        profile(args.profile)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
