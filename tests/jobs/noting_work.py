"""Unit functions that note how their unit was run: its OpenCV threads, its turn."""

from __future__ import annotations

from pathlib import Path

import cv2

from peoplepose.jobs.plan import Unit
from peoplepose.jobs.schedule import UnitOutcome, run_unit
from peoplepose.pipeline.settings import RunSettings


def threads_file(part_dir: Path, unit: Unit) -> Path:
    """Where the unit's thread count goes: beside the run folder."""
    return part_dir.parents[2] / f"{unit.stem}.{unit.tag}.threads"


def notes_threads(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Write cv2.getNumThreads() as the unit starts, then run it."""
    threads_file(part_dir, unit).write_text(str(cv2.getNumThreads()))
    return run_unit(unit, settings, part_dir)


def notes_turn(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Append the unit's recording to a list beside the run folder, then run it."""
    with (part_dir.parents[2] / "turns.txt").open("a") as handle:
        handle.write(f"{unit.stem}\n")
    return run_unit(unit, settings, part_dir)
