"""benchmarks/floor.py: a fitted floor against the synth camera pose."""

from __future__ import annotations

from types import ModuleType

import numpy as np
import pytest
from benchscripts import load_benchmark

from peoplepose.detectors.ground import GroundPlane
from peoplepose.synth.layout import CameraPose


@pytest.fixture(scope="module")
def floor() -> ModuleType:
    """The benchmark script, imported as a module."""
    return load_benchmark("floor")


def test_the_true_floor_of_a_pitched_camera_is_right_and_a_desk_top_is_high(
    floor: ModuleType,
) -> None:
    pose = CameraPose(2.3, np.radians(-30.0), np.radians(2.0))
    normal, offset = floor.true_floor(pose)
    assert np.degrees(np.arccos(-normal[1])) == pytest.approx(30.0, abs=0.1)  # roll 2 deg
    plane = GroundPlane(tuple(normal), offset, 100, 0.5)
    assert floor.outcome(plane, pose, 0.05, 3.0) == "right"
    desk = GroundPlane(tuple(normal), offset - 0.74, 100, 0.5)
    assert floor.outcome(desk, pose, 0.05, 3.0) == "high"
    tilted = GroundPlane((0.0, -1.0, 0.0), offset, 100, 0.5)  # the pitch missed
    assert floor.outcome(tilted, pose, 0.05, 3.0) == "wrong"
    assert floor.outcome(None, pose, 0.05, 3.0) == "none"


def test_the_office_whose_desk_hides_the_floor_gets_its_floor(floor: ModuleType) -> None:
    # office seed 4: a desk right in front of a level camera at 1.29 m fills the lower image
    tallies = floor.recording_tallies("office", 4, 1, 0.05, 3.0)
    assert {way: (t.frames, t.right, t.high) for way, t in tallies.items()} == {
        "fit": (1, 1, 0),
        "held": (1, 1, 0),
    }
    table = floor.floor_table("t", {"office": tallies})
    assert "| office | 1 | 1.00 (0, 0) | 1.00 (0, 0) |" in table
