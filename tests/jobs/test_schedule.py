"""How units are run: the OpenCV threads each gets (``--jobs N`` means N cores), their turn."""

from __future__ import annotations

from pathlib import Path

import cv2
import pytest
from noting_work import notes_threads, notes_turn
from outputs import run_outputs

from peoplepose.jobs.runner import run
from peoplepose.jobs.schedule import threads_per_unit
from peoplepose.pipeline.settings import RunSettings

SETTINGS = RunSettings(detectors=("ppm",))


@pytest.mark.parametrize(
    ("jobs", "units", "threads"), [(1, 1, 1), (1, 8, 1), (2, 8, 1), (2, 1, 2), (4, 2, 2), (3, 2, 1)]
)
def test_cores_are_shared_by_the_units_that_run_at_once(
    jobs: int, units: int, threads: int
) -> None:
    assert threads_per_unit(jobs, units) == threads


def noted(folder: Path) -> dict[str, int]:
    return {p.name.split(".")[0]: int(p.read_text()) for p in folder.glob("*.threads")}


def test_one_job_runs_on_one_thread_and_restores_the_callers(
    tmp_path: Path, recordings: list[Path]
) -> None:
    before = cv2.getNumThreads()
    cv2.setNumThreads(3)
    out = tmp_path / "run" / "out"
    out.parent.mkdir()
    try:
        run(recordings[:2], out, SETTINGS, jobs=1, quiet=True, report=False, work=notes_threads)
        assert noted(out.parent) == {"lab": 1, "crowd": 1}
        assert cv2.getNumThreads() == 3
    finally:
        cv2.setNumThreads(before)


def test_a_lone_unit_gets_every_core_of_the_run(tmp_path: Path, recordings: list[Path]) -> None:
    out = tmp_path / "run" / "out"
    out.parent.mkdir()
    run(recordings[:1], out, SETTINGS, jobs=2, quiet=True, report=False, work=notes_threads)
    assert noted(out.parent) == {"lab": 2}


def test_outputs_do_not_depend_on_the_threads_a_unit_gets(
    tmp_path: Path, recordings: list[Path]
) -> None:
    settings = RunSettings(detectors=("hog", "face", "fusion"))
    for jobs in (1, 2):
        out = tmp_path / f"jobs{jobs}" / "out"
        out.parent.mkdir()
        run(recordings[:1], out, settings, jobs=jobs, quiet=True, report=False, work=notes_threads)
        assert noted(out.parent) == {"lab": jobs}
    assert run_outputs(tmp_path / "jobs1" / "out", ["lab"]) == run_outputs(
        tmp_path / "jobs2" / "out", ["lab"]
    )


def test_the_biggest_units_go_first(tmp_path: Path, recordings: list[Path]) -> None:
    out = tmp_path / "run" / "out"
    out.parent.mkdir()
    smallest_first = sorted(recordings, key=lambda p: p.stat().st_size)
    run(smallest_first, out, SETTINGS, jobs=1, quiet=True, report=False, work=notes_turn)
    turns = (out.parent / "turns.txt").read_text().split()
    assert turns == [p.stem for p in reversed(smallest_first)]
