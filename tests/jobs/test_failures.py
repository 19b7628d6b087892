"""Failure isolation: bad recordings, a detector failing on a frame, dying workers."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from dying import always_dies, dies_on_first_try
from outputs import assert_verified, file_hashes, run_args, run_outputs, table_rows

from peoplepose.cli import main
from peoplepose.detectors.ppm import PpmDetector
from peoplepose.errors import ParameterError
from peoplepose.frame import Frame
from peoplepose.jobs.backends import parallel_backend
from peoplepose.jobs.manifest import Manifest
from peoplepose.jobs.runner import run
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.settings import RunSettings

FAST = RunSettings(detectors=("multimask", "ppm"))


def test_bad_recordings_fail_alone_and_exit_1(
    recordings: list[Path], shared_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "in"
    folder.mkdir()
    good = [shutil.copy(p, folder / p.name) for p in recordings[:2]]
    truncated = folder / "truncated.mcap"
    data = recordings[2].read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    shutil.copy(shared_data / "recordings" / "ros1" / "example.bag", folder)
    inputs = sorted(folder.iterdir())
    before = file_hashes(inputs)
    out = tmp_path / "out"
    argv = run_args(inputs, out)
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "2 recording(s) failed" in err
    assert "truncated" in err and "example" in err and "no depth stream" in err
    assert file_hashes(inputs) == before
    assert_verified([Path(p) for p in good], out)
    summary = pq.read_table(out / "summary.parquet").to_pylist()
    status = {row["recording"]: row["status"] for row in summary}
    assert status["truncated"] == status["example"] == "failed"
    assert status["lab"] == status["crowd"] == "ok"
    manifest = Manifest.load(out, FAST.fingerprint()).recordings
    assert manifest["example"]["status"] == "failed"
    assert "no depth stream" in manifest["example"]["error"]
    assert manifest["truncated"]["status"] == "failed" and manifest["truncated"]["error"]
    assert manifest["lab"]["status"] == "ok"


def test_a_detector_failing_on_one_frame_keeps_the_rest(
    recordings: list[Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    detect = PpmDetector.detect

    def fails_on_frame_5(self: PpmDetector, frame: Frame) -> PeoplePoseList:
        if frame.index == 5:
            raise RuntimeError("boom on frame 5")
        return detect(self, frame)

    monkeypatch.setattr(PpmDetector, "detect", fails_on_frame_5)
    result = run(
        recordings[:1],
        tmp_path,
        FAST,
        backend="sequential",
        quiet=True,
        slice_frames=10,
        report=False,
    )
    assert not result.failures
    rows = table_rows(tmp_path / "frames" / "lab.parquet")
    assert len(rows) == 24 * 2
    failed = [r for r in rows if r["status"] == "error"]
    assert [(r["method"], r["frame_index"]) for r in failed] == [("ppm", 5)]
    assert "boom on frame 5" in failed[0]["error"]
    assert {r["status"] for r in rows if r not in failed} <= {"ok"}
    summary = {(r["recording"], r["method"]): r for r in result.summary.to_pylist()}
    assert summary[("lab", "ppm")]["status"] == "partial"
    assert_verified(recordings[:1], tmp_path)


def test_a_dying_worker_is_retried_and_nothing_counts_twice(
    recordings: list[Path], long_recording: Path, tmp_path: Path
) -> None:
    inputs = [recordings[0], long_recording]
    out = tmp_path / "out"
    result = run(
        inputs, out, FAST, jobs=2, quiet=True, slice_frames=24, report=False, work=dies_on_first_try
    )
    assert not result.failures
    attempts = sorted(p.read_text() for p in tmp_path.glob("*.attempts"))
    assert attempts == ["2"]
    reference = run(
        inputs, tmp_path / "ref", FAST, jobs=1, quiet=True, slice_frames=24, report=False
    )
    assert not reference.failures
    assert run_outputs(out, ["lab", "long"]) == run_outputs(tmp_path / "ref", ["lab", "long"])
    assert len(table_rows(out / "frames" / "long.parquet")) == 48 * 2


def test_a_unit_that_always_kills_its_worker_is_reported(
    recordings: list[Path], long_recording: Path, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    result = run(
        [recordings[0], long_recording],
        out,
        FAST,
        jobs=2,
        quiet=True,
        slice_frames=24,
        report=False,
        work=always_dies,
        retries=1,
    )
    assert list(result.failures) == ["long"]
    assert "worker died 2 times" in result.failures["long"]
    assert (tmp_path / "long.all.attempts").exists() is False
    attempts = [p.read_text() for p in tmp_path.glob("long.*.attempts")]
    assert attempts == ["2"]
    assert sorted(result.outputs) == ["lab"]
    assert Manifest.load(out, FAST.fingerprint()).recordings["long"]["status"] == "failed"


def test_ray_backend_without_ray_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # what `import ray` meets where it is absent
    with (
        pytest.raises(ParameterError, match=r"pip install 'peoplepose\[ray\]'"),
        parallel_backend("ray", 2, None),
    ):
        pass
