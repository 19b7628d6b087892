"""Small synthetic recordings shared by the jobs tests, made once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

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
