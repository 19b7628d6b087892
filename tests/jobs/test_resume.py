"""Resuming: a rerun redoes nothing; changed inputs or settings are redone; kill -9 is safe."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from outputs import assert_verified, leftovers, run_args, run_outputs

from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

FAST = RunSettings(detectors=("multimask", "ppm"))
REPO = Path(__file__).resolve().parents[2]


def output_mtimes(out_dir: Path) -> dict[str, int]:
    """Modification times of the recordings' outputs (not the summary, rewritten each run)."""
    files = [*out_dir.glob("*.mcap"), *out_dir.glob("*/*.parquet")]
    return {str(p.relative_to(out_dir)): p.stat().st_mtime_ns for p in files}


def test_rerun_redoes_nothing(recordings: list[Path], tmp_path: Path) -> None:
    out = tmp_path / "out"
    first = run(recordings, out, FAST, jobs=1, quiet=True, slice_frames=10, report=False)
    assert sorted(first.outputs) == sorted(p.stem for p in recordings)
    manifest = json.loads((out / "manifest.json").read_text())
    before = output_mtimes(out)
    second = run(recordings, out, FAST, jobs=1, quiet=True, slice_frames=10, report=False)
    assert second.outputs == {}
    assert not second.failures
    assert output_mtimes(out) == before
    assert json.loads((out / "manifest.json").read_text()) == manifest
    assert second.summary.equals(first.summary)  # from the tables, first from memory
    assert list(second.summary.column("recording").to_pylist()).count("ALL") == 2


def test_a_recording_done_before_its_match_table_existed_is_redone(
    recordings: list[Path], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    run(recordings, out, FAST, jobs=1, quiet=True, slice_frames=10, report=False)
    stem = recordings[0].stem
    (out / "matches" / f"{stem}.parquet").unlink()
    again = run(recordings, out, FAST, jobs=1, quiet=True, slice_frames=10, report=False)
    assert sorted(again.outputs) == [stem]
    assert (out / "matches" / f"{stem}.parquet").is_file()


def test_changed_input_or_settings_are_redone(tmp_path: Path) -> None:
    inputs = [
        write_recording(tmp_path / f"r{i}.mcap", frames=8, seed=i, width=160, height=120)
        for i in range(2)
    ]
    out = tmp_path / "out"
    run(inputs, out, FAST, jobs=1, quiet=True, report=False)
    write_recording(inputs[1], frames=10, seed=5, width=160, height=120)
    changed = run(inputs, out, FAST, jobs=1, quiet=True, report=False)
    assert sorted(changed.outputs) == ["r1"]
    assert len(run_outputs(out, ["r1"])["frames/r1"]) == 10 * 2
    other = run(
        inputs, out, RunSettings(detectors=("multimask",)), jobs=1, quiet=True, report=False
    )
    assert sorted(other.outputs) == ["r0", "r1"]
    assert {row["method"] for row in run_outputs(out, ["r0"])["frames/r0"]} == {"multimask"}
    resliced = run(
        inputs,
        out,
        RunSettings(detectors=("multimask",)),
        jobs=1,
        quiet=True,
        slice_frames=4,
        report=False,
    )
    assert sorted(resliced.outputs) == ["r0", "r1"]


def units_done(out: Path) -> int:
    """Units recorded in a run's manifest so far."""
    try:
        data = json.loads((out / "manifest.json").read_text())
    except (OSError, ValueError):
        return 0
    return sum(len(entry.get("units", {})) for entry in data["recordings"].values())


@pytest.mark.slow
def test_killed_run_resumes_to_the_uninterrupted_outputs(
    recordings: list[Path], long_recording: Path, tmp_path: Path
) -> None:
    inputs = [recordings[0], long_recording]
    stems = [p.stem for p in inputs]
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "peoplepose", *run_args(inputs, out, "--slice-frames", "6")]
    process = subprocess.Popen(
        command,
        cwd=REPO,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while units_done(out) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert process.poll() is None, "the run ended before it could be killed"
        os.killpg(process.pid, signal.SIGKILL)
    finally:
        process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL
    done_at_kill = units_done(out)
    assert 3 <= done_at_kill < 12
    assert not (out / "summary.parquet").exists()

    resumed = run(inputs, out, FAST, jobs=2, quiet=True, slice_frames=6, report=False)
    assert not resumed.failures
    whole = run(inputs, tmp_path / "whole", FAST, jobs=1, quiet=True, slice_frames=6, report=False)
    assert run_outputs(out, stems) == run_outputs(tmp_path / "whole", stems)
    assert_verified(inputs, out)
    assert leftovers(out) == []
    assert whole.summary.num_rows == resumed.summary.num_rows
