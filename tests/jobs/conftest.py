"""Small synthetic recordings shared by the jobs tests, made once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

SIZE = {"width": 160, "height": 120}


@pytest.fixture(scope="session")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """Three short recordings of different scenes (24, 20 and 16 frames)."""
    folder = tmp_path_factory.mktemp("inputs")
    scenes = (("lab", 24), ("crowd", 20), ("partial", 16))
    return [
        write_recording(folder / f"{scene}.mcap", scene=scene, frames=n, seed=i, **SIZE)
        for i, (scene, n) in enumerate(scenes)
    ]


@pytest.fixture(scope="session")
def long_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One recording long enough to be cut into several slices (48 frames)."""
    out = tmp_path_factory.mktemp("long") / "long.mcap"
    return write_recording(out, scene="lab", frames=48, seed=7, **SIZE)


@pytest.fixture(scope="session")
def one_worker_run(
    recordings: list[Path], long_recording: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[list[Path], Path]:
    """The inputs and output folder of the reference run: every recording, multimask and ppm,
    one worker, slices of 16 frames (what the other backends must reproduce)."""
    inputs = [*recordings, long_recording]
    out = tmp_path_factory.mktemp("one_worker") / "out"
    settings = RunSettings(detectors=("multimask", "ppm"))
    result = run(inputs, out, settings, jobs=1, quiet=True, slice_frames=16, report=False)
    assert not result.failures
    return inputs, out
