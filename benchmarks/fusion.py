"""Speed and accuracy of fusion next to the base detectors, on one core.

Speed: ms/frame (wall and CPU) of fusion alone and of the four base detectors run one after
another on the real 640x480 uc3m frames (caches cleared, so the floor fit is included), fusion
both as stills (reset before every frame: with ``full_hog``/``full_face`` on, hog and face
scan the whole frame every frame) and as streams (each frame repeated ``--stream`` times:
whole-frame scans, when on, every n-th frame only), and on a busy stream: ``--stream``
frames of a scene family (``--family``, default groups) whose first frame shows 4-6 people,
the floor carried from frame to frame.
``--stages`` prints per-stage CPU times; ``--profile`` prints fusion's top cProfile entries.
``--accuracy`` prints F1 (TP/FP/FN) per real set, scored as independent stills (fusion is
reset before each frame), and per synthetic preset, scored as sequences the way a user runs
them: the demo's recordings (its scenes, frame counts and seeds, 640x480 at 30 fps) rendered
again for each base seed of ``--seeds`` (0 is the demo itself), totals over the seeds, for
fusion and every single base detector, with the official scoring at 0.5 m.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Iterable  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402

from peoplepose.commands.demo import DEMO_SCENES  # noqa: E402
from peoplepose.detectors.base import make_detector  # noqa: E402
from peoplepose.detectors.fusion.detector import DEFAULT_CANNY  # noqa: E402
from peoplepose.frame import Frame  # noqa: E402
from peoplepose.io.importers.uc3m import read_frames, to_frame  # noqa: E402
from peoplepose.metrics.counts import Totals, score_frame  # noqa: E402
from peoplepose.metrics.truth import frame_truth  # noqa: E402
from peoplepose.synth import render_frames  # noqa: E402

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


def accuracy(seeds: list[int], fps: float) -> None:
    """Print the F1 (TP/FP/FN) tables: real sets as stills, the demo's synthetic recordings
    as sequences (preset ``i`` of the demo list rendered with seed ``base + i`` for every
    base seed), each preset's totals over the seeds, and fusion's gap to the best single one."""
    names = ("fusion", *BASE)
    print("| set          | " + "  ".join(f"{n:>20}" for n in names))
    for folder in ("depth", "height"):
        data = real_frames(folder)
        _row(folder, {n: score(n, data, stills=True) for n in names})
    union = {n: Totals() for n in names}
    for index, (scene, frames) in enumerate(DEMO_SCENES):
        totals = {n: Totals() for n in names}
        for base in seeds:
            data = synth_frames(scene, frames, base + index, fps)
            for n in names:
                totals[n].merge(score(n, data, stills=False))
        for n, t in totals.items():
            union[n].merge(t)
        best = max((totals[n].f1 or 0.0) for n in BASE)
        _row(scene, totals)
        print(f"|   fusion - best single: {(totals['fusion'].f1 or 0.0) - best:+.3f}")
    _row("synth union", union)


def _run(names: tuple[str, ...], frames: list[Frame], stills: bool) -> tuple[float, float]:
    """Wall and CPU milliseconds per frame of the detectors together, caches cleared before
    each frame (floor fit included); ``stills`` resets the stateful ones before every frame."""
    detectors = [make_detector(n) for n in names]
    start, cpu = time.perf_counter(), time.process_time()
    for frame in frames:
        frame.cache.clear()
        for detector in detectors:
            reset = getattr(detector, "reset", None)
            if reset is not None and (stills or frame.index == 0):
                reset()
            detector.detect(frame)
    wall = (time.perf_counter() - start) * 1000 / len(frames)
    return wall, (time.process_time() - cpu) * 1000 / len(frames)


def stream(frames: list[Frame], length: int) -> list[Frame]:
    """Each real frame as a still stream of ``length`` frames 1/30 s apart (index 0 first)."""
    return [
        replace(frame, index=k, stamp_ns=k * 33_333_333, cache={})
        for frame in frames
        for k in range(length)
    ]


def busy_stream(family: str, length: int, people: tuple[int, int] = (4, 6)) -> list[Frame]:
    """``length`` frames (30 fps) of the first tuning seed of ``family`` whose first frame
    shows between ``people`` people (4-6: the issue's busy frames)."""
    for seed in range(50):
        first = next(iter(render_frames(family, 1, seed, 30.0))).to_frame()
        truth = frame_truth(first)
        if truth is not None and people[0] <= len(truth.positions) <= people[1]:
            return [f.to_frame() for f in render_frames(family, length, seed, 30.0)]
    msg = f"no seed of {family!r} below 50 shows {people[0]}-{people[1]} people"
    raise SystemExit(msg)


def _report(label: str, times: list[tuple[float, float]]) -> None:
    wall = statistics.median(t[0] for t in times)
    cpu = statistics.median(t[1] for t in times)
    print(
        f"{label:31} {wall:6.1f} ms/frame {1000 / wall:5.1f} fps"
        f"  (CPU {cpu:5.1f} ms, {1000 / cpu:5.1f} fps)"
    )


def speed(runs: int, length: int, family: str) -> None:
    """Print ms/frame (wall and CPU, medians of ``runs``) and fps per real set: fusion on stills
    (reset before every frame: hog and face, when their whole-frame pass is on, scan it every
    frame), fusion on streams of ``length`` frames (whole-frame scans, when on, every
    ``full_frame_every_n``-th frame; the issue's target), and the four base detectors one
    after another."""
    for folder in ("depth", "height"):
        frames = real_frames(folder)
        cases = (
            ("fusion stills", ("fusion",), frames, True),
            (f"fusion stream x{length}", ("fusion",), stream(frames, length), False),
            ("+".join(BASE), BASE, frames, True),
        )
        for label, names, data, stills in cases:
            _report(f"{folder:6} {label}", [_run(names, data, stills) for _ in range(runs)])
    busy = busy_stream(family, length)
    for label, names in (("fusion stream", ("fusion",)), ("+".join(BASE), BASE)):
        times = [_run(names, busy, stills=False) for _ in range(runs)]
        _report(f"{family[:6]:6} {label}", times)


def stages(runs: int) -> None:
    """Print CPU ms/frame of fusion's stages, each on the real frames with the work before it
    cached: floor fit, full-res depth edges, tabletop and ppm (half-res), whole-frame hog, face."""
    from peoplepose.detectors import geometry as geo
    from peoplepose.detectors.fusion import FusionDetector
    from peoplepose.detectors.fusion.depth import full_size, share_depth_work, subsampled

    fusion = FusionDetector()
    p = fusion.params
    frames = real_frames("depth") + real_frames("height")
    total = dict.fromkeys(("floor", "depth edges", "tabletop", "ppm", "hog", "face"), 0.0)
    for _ in range(runs):
        for frame in frames:
            frame.cache.clear()
            clock = time.process_time()

            def lap(stage: str) -> None:
                nonlocal clock
                now = time.process_time()
                total[stage] += now - clock
                clock = now

            geo.ground_plane(frame)
            lap("floor")
            small = subsampled(frame, p.depth_step_px)
            share_depth_work(frame, small, p.depth_step_px, DEFAULT_CANNY)
            lap("depth edges")
            for name in ("tabletop", "ppm"):
                full_size(fusion.detectors[name].detect(small), frame, p.depth_step_px)
                lap(name)
            for name in ("hog", "face"):
                if frame.rgb is not None:
                    fusion.detectors[name].detect(frame)
                lap(name)
    for stage, seconds in total.items():
        print(f"{stage:12} {seconds * 1000 / (runs * len(frames)):6.2f} ms CPU/frame")


def profile(top: int) -> None:
    """Print fusion's top cProfile entries (cumulative) over both real sets, three passes."""
    frames = real_frames("depth") + real_frames("height")
    profiler = cProfile.Profile()
    profiler.enable()
    for _ in range(3):
        _run(("fusion",), frames, stills=True)
    profiler.disable()
    pstats.Stats(profiler).sort_stats("tottime").print_stats(top)


def main() -> int:
    """Speed by default; ``--accuracy`` and ``--profile`` add their tables."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=3, help="speed runs, medians kept (0: none)")
    parser.add_argument("--accuracy", action="store_true", help="print the F1 tables")
    parser.add_argument("--profile", type=int, default=0, help="print this many cProfile rows")
    parser.add_argument("--stream", type=int, default=30, help="frames per real still stream")
    parser.add_argument("--stages", action="store_true", help="print per-stage CPU times")
    parser.add_argument(
        "--family", default="groups", help="scene family of the busy stream (4-6 people)"
    )
    parser.add_argument(
        "--seeds", default="0,6,12", help="base seeds of the demo's recordings (0: the demo's)"
    )
    parser.add_argument("--fps", type=float, default=30.0, help="frame rate of the synthetic ones")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    if args.runs > 0:
        speed(args.runs, args.stream, args.family)
    if args.stages:
        stages(args.runs)
    if args.accuracy:
        accuracy([int(s) for s in args.seeds.split(",")], args.fps)
    if args.profile:
        profile(args.profile)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
