"""Outputs never depend on how a run ran: one worker, loky, a dask cluster, slices."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from dying import dies_on_first_try
from outputs import assert_verified, run_outputs

from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings

FAST = RunSettings(detectors=("multimask", "ppm"))
TRACKED = RunSettings(detectors=("multimask", "ppm", "fusion"))


@pytest.fixture(scope="module")
def dask_scheduler() -> Iterator[str]:
    """A real dask.distributed LocalCluster of two single-thread worker processes."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


@pytest.mark.slow
def test_loky_and_dask_give_the_outputs_of_one_worker(
    one_worker_run: tuple[list[Path], Path], tmp_path: Path, dask_scheduler: str
) -> None:
    inputs, one = one_worker_run
    stems = [p.stem for p in inputs]
    results = {
        "loky": run(
            inputs, tmp_path / "loky", FAST, jobs=2, quiet=True, slice_frames=16, report=False
        ),
        "dask": run(
            inputs,
            tmp_path / "dask",
            FAST,
            backend="dask",
            scheduler=dask_scheduler,
            quiet=True,
            slice_frames=16,
            report=False,
        ),
    }
    assert all(not r.failures for r in results.values())
    reference = run_outputs(one, stems)
    assert len(reference["long.mcap"]) > 0
    assert len(reference["frames/long"]) == 48 * 2
    for name in ("loky", "dask"):
        assert run_outputs(tmp_path / name, stems) == reference, name
        assert_verified(inputs, tmp_path / name)


def test_slices_give_the_outputs_of_a_whole_recording(long_recording: Path, tmp_path: Path) -> None:
    whole = run([long_recording], tmp_path / "whole", FAST, jobs=1, quiet=True, report=False)
    sliced = run(
        [long_recording],
        tmp_path / "sliced",
        FAST,
        jobs=2,
        quiet=True,
        slice_frames=10,
        report=False,
    )
    assert not whole.failures and not sliced.failures
    assert len(whole.outputs) == len(sliced.outputs) == 1
    assert run_outputs(tmp_path / "sliced", ["long"]) == run_outputs(tmp_path / "whole", ["long"])


def test_tracked_outputs_depend_on_slice_frames_not_on_jobs(
    long_recording: Path, tmp_path: Path
) -> None:
    one = run(
        [long_recording],
        tmp_path / "one",
        TRACKED,
        jobs=1,
        quiet=True,
        slice_frames=20,
        report=False,
    )
    two = run(
        [long_recording],
        tmp_path / "two",
        TRACKED,
        jobs=2,
        quiet=True,
        slice_frames=20,
        report=False,
    )
    assert not one.failures and not two.failures
    assert run_outputs(tmp_path / "two", ["long"]) == run_outputs(tmp_path / "one", ["long"])
    fusion = [
        m for m in run_outputs(tmp_path / "one", ["long"])["long.mcap"] if m[0] == "/people/fusion"
    ]
    assert len(fusion) == 48


@pytest.mark.slow
def test_a_dask_worker_killed_mid_slice_is_recovered_and_nothing_counts_twice(
    recordings: list[Path], long_recording: Path, tmp_path: Path, dask_scheduler: str
) -> None:
    inputs = [recordings[0], long_recording]
    stems = [p.stem for p in inputs]
    out = tmp_path / "out"
    result = run(
        inputs,
        out,
        FAST,
        backend="dask",
        scheduler=dask_scheduler,
        quiet=True,
        slice_frames=24,
        report=False,
        work=dies_on_first_try,
    )
    assert not result.failures
    assert sorted(p.read_text() for p in tmp_path.glob("*.attempts")) == ["2"]
    reference = run(
        inputs, tmp_path / "ref", FAST, jobs=1, quiet=True, slice_frames=24, report=False
    )
    assert not reference.failures
    assert run_outputs(out, stems) == run_outputs(tmp_path / "ref", stems)
    assert_verified(inputs, out)
