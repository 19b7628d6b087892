"""Unit functions that kill their worker process, to test recovery on every backend."""

from __future__ import annotations

import os
from pathlib import Path

from peoplepose.jobs.plan import Unit
from peoplepose.jobs.schedule import UnitOutcome, run_unit
from peoplepose.pipeline.settings import RunSettings


def marker(part_dir: Path, unit: Unit) -> Path:
    """A file beside the run folder counting the attempts at a unit."""
    return part_dir.parents[2] / f"{unit.stem}.{unit.tag}.attempts"


def count_attempt(part_dir: Path, unit: Unit) -> int:
    """Count one more attempt at ``unit``; returns how many there were."""
    path = marker(part_dir, unit)
    attempts = int(path.read_text()) + 1 if path.exists() else 1
    path.write_text(str(attempts))
    return attempts


def dies_on_first_try(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Kill the worker the first time the last slice of ``long`` runs."""
    if unit.stem == "long" and unit.start_ns is not None and count_attempt(part_dir, unit) == 1:
        os._exit(3)
    return run_unit(unit, settings, part_dir)


def always_dies(unit: Unit, settings: RunSettings, part_dir: Path) -> UnitOutcome:
    """Kill the worker every time the first slice of ``long`` runs."""
    if unit.stem == "long" and unit.start_ns is None:
        count_attempt(part_dir, unit)
        os._exit(3)
    return run_unit(unit, settings, part_dir)
