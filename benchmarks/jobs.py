"""Batch-run benchmark: parallel speed-up, the pipeline's own cost, and peak memory.

Run ``python benchmarks/jobs.py [--cache DIR] [--long-frames 3000] [--repeat 3]``; the
synthetic inputs are generated once into the cache folder. Each timing is the median of
``--repeat`` runs (at least ``CHEAP_REPEAT`` for the sub-second own-cost rows), the runs
being compared taken in turn, each started after ``os.sync`` so that the disk writeback of
one run does not slow the next. ``--jobs 1`` is one worker (OpenCV on one thread; its MCAP
chunks are read ahead in a second thread), so the speed-ups are those of adding workers. The
own-cost rows give CPU time too. Prints one table; not a timed test.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from mcap.reader import make_reader

from peoplepose.detectors import REGISTRY, DetectorSpec
from peoplepose.detectors.params import Params
from peoplepose.frame import Frame
from peoplepose.io.readahead import READ_AHEAD_VARIABLE
from peoplepose.jobs.runner import run
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

MANY = 8
CHEAP_REPEAT = 9
MANY_FRAMES = 60
SIZE: dict[str, Any] = {"width": 320, "height": 240}
LONG_SIZE: dict[str, Any] = {"width": 160, "height": 120}
MEMORY_SCRIPT = """
import json, resource, sys
from pathlib import Path
from joblib.externals.loky import get_reusable_executor
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
run([Path(sys.argv[1])], Path(sys.argv[2]), RunSettings(detectors=("multimask", "ppm")),
    jobs=2, quiet=True, report=False)
get_reusable_executor().shutdown(wait=True)
own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
print(json.dumps({"main_mib": own / 1024, "worker_mib": child / 1024}))
"""


@dataclass(frozen=True)
class NoParams(Params):
    """A detector without parameters."""


class NoneDetector:
    """Finds nobody, at no cost: what is left of a run is the pipeline's own work."""

    name = "none"
    requires = frozenset({"depth"})

    def __init__(self, params: NoParams) -> None:
        self.params = params

    def detect(self, frame: Frame) -> PeoplePoseList:
        """An empty list for the frame."""
        return PeoplePoseList(method=self.name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)


def register_none() -> None:
    """Add the do-nothing detector to this process's registry (the benchmark's only)."""
    spec = DetectorSpec(NoneDetector, NoParams, NoneDetector.requires, "does nothing")
    REGISTRY[spec.cls.name] = spec  # type: ignore[index]


def inputs(cache: Path, long_frames: int) -> tuple[list[Path], Path, Path]:
    """The benchmark's recordings, generated on first use."""
    cache.mkdir(parents=True, exist_ok=True)
    scenes = ("lab", "living_room", "crowd", "low_robot")
    many = []
    for i in range(MANY):
        path = cache / f"many{i}.mcap"
        if not path.exists():
            write_recording(path, scene=scenes[i % 4], frames=MANY_FRAMES, seed=i, **SIZE)
        many.append(path)
    long = cache / f"long{long_frames}.mcap"
    if not long.exists():
        write_recording(long, scene="lab", frames=long_frames, seed=99, **LONG_SIZE)
    short = cache / f"long{long_frames // 10}.mcap"
    if not short.exists():
        write_recording(short, scene="lab", frames=long_frames // 10, seed=99, **LONG_SIZE)
    return many, long, short


class Timing(NamedTuple):
    """Wall seconds of a call, and CPU seconds of this process (every thread) in it; a
    1-worker run runs in this process, so that is its whole CPU time."""

    wall: float
    cpu: float


def timed(action: Callable[[], object]) -> Timing:
    """Time one call, started with the disk idle (``os.sync`` first): the writeback of what an
    earlier run wrote does not count against this one."""
    os.sync()
    started, cpu = time.perf_counter(), time.process_time()
    action()
    return Timing(time.perf_counter() - started, time.process_time() - cpu)


def timed_run(paths: list[Path], out: Path, settings: RunSettings, jobs: int) -> Timing:
    """Wall and CPU time of a fresh run (its output folder emptied first)."""
    shutil.rmtree(out, ignore_errors=True)

    def go() -> None:
        result = run(paths, out, settings, jobs=jobs, quiet=True, report=False)
        if result.failures:
            raise SystemExit(f"benchmark run failed: {result.failures}")

    return timed(go)


def medians(runs: dict[str, Callable[[], Timing]], repeat: int) -> dict[str, Timing]:
    """The median wall and CPU times of each run, the runs taken in turn ``repeat`` times."""
    times: dict[str, list[Timing]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, action in runs.items():
            times[name].append(action())
    return {
        name: Timing(*(statistics.median(column) for column in zip(*values, strict=True)))
        for name, values in times.items()
    }


def raw_iteration(paths: list[Path]) -> Timing:
    """Wall and CPU time of iterating every raw message of ``paths`` with the mcap reader."""

    def go() -> None:
        for path in paths:
            with path.open("rb") as handle:
                for _ in make_reader(handle).iter_messages():
                    pass

    return timed(go)


def without_read_ahead(action: Callable[[], Timing]) -> Timing:
    """``action`` with chunks read in the worker's own thread (``PEOPLEPOSE_READ_AHEAD=0``)."""
    before = os.environ.get(READ_AHEAD_VARIABLE)
    os.environ[READ_AHEAD_VARIABLE] = "0"
    try:
        return action()
    finally:
        if before is None:
            del os.environ[READ_AHEAD_VARIABLE]
        else:
            os.environ[READ_AHEAD_VARIABLE] = before


def peak_memory(path: Path, out: Path) -> dict[str, float]:
    """Max RSS of a run of ``path`` in a fresh process (2 loky workers): main and a worker."""
    shutil.rmtree(out, ignore_errors=True)
    done = subprocess.run(
        [sys.executable, "-c", MEMORY_SCRIPT, str(path), str(out)],
        check=True,
        capture_output=True,
        text=True,
    )
    found: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return found


def main() -> int:
    """Run every measurement and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cache", type=Path, default=Path("/tmp/peoplepose-bench"))
    parser.add_argument("--long-frames", type=int, default=3000)
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (median)")
    args = parser.parse_args()
    many, long, short = inputs(args.cache, args.long_frames)
    work = args.cache / "out"
    rows: list[tuple[str, str, str]] = []
    default = RunSettings()
    frames = MANY * MANY_FRAMES

    tracked = RunSettings(detectors=("multimask", "ppm", "tabletop"))
    register_none()
    nothing_set = RunSettings(detectors=("none",))
    timings = medians(
        {
            "one": lambda: timed_run(many, work, default, 1),
            "two": lambda: timed_run(many, work, default, 2),
            "long_one": lambda: timed_run([long], work, tracked, 1),
            "long_two": lambda: timed_run([long], work, tracked, 2),
        },
        args.repeat,
    )
    timings |= medians(  # sub-second and noisy: more runs for a steadier median
        {
            "nothing": lambda: timed_run(many, work, nothing_set, 1),
            "nothing_in_turn": lambda: without_read_ahead(
                lambda: timed_run(many, work, nothing_set, 1)
            ),
            "raw": lambda: raw_iteration(many),
            "long_nothing": lambda: timed_run([long], work, nothing_set, 1),
            "long_raw": lambda: raw_iteration([long]),
        },
        max(args.repeat, CHEAP_REPEAT),
    )
    found = {name: timing.wall for name, timing in timings.items()}
    one, two, nothing, raw = found["one"], found["two"], found["nothing"], found["raw"]
    rows.append(
        (
            f"{MANY} recordings x {MANY_FRAMES} frames, default detectors, 1 worker",
            f"{one:.1f} s",
            f"{frames / one:.1f} fps",
        )
    )
    rows.append(("  same, 2 workers", f"{two:.1f} s", f"speed-up {one / two:.2f}x (target 1.8)"))
    rows.append(
        (
            f"1 recording x {args.long_frames} frames {LONG_SIZE['width']}x"
            f"{LONG_SIZE['height']}, multimask+ppm+tabletop, 500-frame slices, 1 worker",
            f"{found['long_one']:.1f} s",
            f"{args.long_frames / found['long_one']:.1f} fps",
        )
    )
    rows.append(
        (
            "  same, 2 workers",
            f"{found['long_two']:.1f} s",
            f"speed-up {found['long_one'] / found['long_two']:.2f}x (target 1.7)",
        )
    )
    rows.append(
        (
            "pipeline own cost (do-nothing detector), 1 worker",
            f"{nothing:.3f} s",
            f"{100 * nothing / one:.1f} % of default (target < 10 %)",
        )
    )
    rows.append(
        (
            "raw mcap iteration of the same inputs",
            f"{raw:.3f} s",
            f"pipeline at {raw / nothing:.3f}x its speed (target >= 0.5)",
        )
    )
    cpu_nothing, cpu_raw = timings["nothing"].cpu, timings["raw"].cpu
    rows.append(
        (
            "  CPU time of both (the pipeline reads chunks ahead in a thread)",
            f"{cpu_nothing:.3f} / {cpu_raw:.3f} s",
            f"pipeline at {cpu_raw / cpu_nothing:.3f}x raw per CPU second",
        )
    )
    in_turn = found["nothing_in_turn"]
    rows.append(
        (
            "  same run, chunks not read ahead (PEOPLEPOSE_READ_AHEAD=0)",
            f"{in_turn:.3f} s",
            f"pipeline at {raw / in_turn:.3f}x raw",
        )
    )
    long_nothing, long_raw = found["long_nothing"], found["long_raw"]
    rows.append(
        (
            f"  same on the {args.long_frames}-frame recording (sliced), and raw iteration",
            f"{long_nothing:.2f} / {long_raw:.2f} s",
            f"pipeline at {long_raw / long_nothing:.2f}x raw",
        )
    )

    for path in (short, long):
        memory = peak_memory(path, work)
        rows.append(
            (
                f"peak memory, {path.stem}, 2 workers",
                f"{memory['main_mib']:.0f} MiB main",
                f"{memory['worker_mib']:.0f} MiB largest worker",
            )
        )

    width = max(len(r[0]) for r in rows)
    for name, value, note in rows:
        print(f"{name:<{width}}  {value:>14}  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
