"""Run work units on the joblib backend; a unit whose worker died is retried, then reported."""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
from joblib import Parallel, delayed

from peoplepose.errors import describe_failure
from peoplepose.jobs.backends import lost_worker_errors, results_as
from peoplepose.jobs.plan import Unit
from peoplepose.jobs.progress import PROGRESS_SUFFIX, ProgressFile
from peoplepose.pipeline.detect import SlicePart, detect_slice
from peoplepose.pipeline.settings import RunSettings

RETRIES = 2


@dataclass(frozen=True)
class UnitOutcome:
    """What a worker returns for one unit: its part, or the error that stopped it."""

    key: str
    part: SlicePart | None
    error: str | None


Work = Callable[[Unit, RunSettings, Path], UnitOutcome]
Record = Callable[[Unit, UnitOutcome], None]


def progress_path(part_dir: Path, unit: Unit) -> Path:
    """Where a unit's worker counts its frames (it also marks the unit as started)."""
    return part_dir / f"{unit.tag}{PROGRESS_SUFFIX}"


def run_unit(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Detect one unit in a worker; errors come back as text, never as a crash of the run."""
    try:
        part_dir.mkdir(parents=True, exist_ok=True)
        progress = ProgressFile(progress_path(part_dir, unit))
        part = detect_slice(
            unit.path, unit.stem, settings, part_dir, unit.start_ns, unit.end_ns, progress
        )
    except Exception as err:
        return UnitOutcome(unit.key, None, describe_failure(err, unit.path))
    return UnitOutcome(unit.key, part, None)


def threads_per_unit(n_jobs: int, units: int) -> int:
    """OpenCV threads for each unit: ``n_jobs`` cores shared by the units that run at once.

    ``--jobs N`` means N cores: N busy workers get one thread each, and when there are fewer
    units than cores the spare cores go to the units' own OpenCV threads.
    """
    return max(1, n_jobs // max(1, min(n_jobs, units)))


def run_marked(
    work: Work, unit: Unit, settings: RunSettings, part_dir: Path, threads: int = 1
) -> UnitOutcome:
    """Mark ``unit`` as started (its progress file), then run ``work`` on ``threads`` threads."""
    part_dir.mkdir(parents=True, exist_ok=True)
    progress_path(part_dir, unit).write_text("0")
    before = cv2.getNumThreads()
    cv2.setNumThreads(threads)
    try:
        return work(unit, settings, part_dir)
    finally:
        cv2.setNumThreads(before)


def schedule(
    units: Sequence[Unit],
    n_jobs: int,
    settings: RunSettings,
    part_root: Path,
    record: Record,
    work: Work = run_unit,
    retries: int = RETRIES,
) -> None:
    """Run every unit and ``record`` each outcome as it arrives, in the calling process.

    The biggest units go first, so that the small ones fill the workers' last gaps.

    When a worker dies, the units of that batch that had started are each run alone, so the
    one that kills its worker is known; it is tried ``retries`` more times, then reported.
    Units that had not started go back to the shared batch, untouched.
    """
    lost = lost_worker_errors()
    attempts: Counter[str] = Counter()
    batch, alone = sorted(units, key=lambda u: -u.size_bytes), deque[Unit]()
    while batch or alone:
        current, batch = (batch, []) if batch else ([alone.popleft()], [])
        by_key = {unit.key: unit for unit in current}
        for unit in current:
            progress_path(part_root / unit.stem, unit).unlink(missing_ok=True)
        parallel = Parallel(n_jobs=n_jobs, return_as=results_as())
        threads = threads_per_unit(n_jobs, len(current))
        try:
            for outcome in parallel(
                delayed(run_marked)(work, unit, settings, part_root / unit.stem, threads)
                for unit in current
            ):
                record(by_key.pop(outcome.key), outcome)
        except lost as err:
            unfinished = list(by_key.values())
            started = [u for u in unfinished if progress_path(part_root / u.stem, u).exists()]
            suspects = started if len(current) > 1 and started else unfinished
            batch = [u for u in unfinished if u not in suspects]
            for unit in suspects:
                attempts[unit.key] += 1
                if attempts[unit.key] <= retries:
                    alone.append(unit)
                    continue
                reason = (
                    f"{unit.path}: worker died {attempts[unit.key]} times ({type(err).__name__})"
                )
                record(unit, UnitOutcome(unit.key, None, reason))
