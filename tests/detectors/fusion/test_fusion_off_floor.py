"""fusion without a floor in view: tabletop and ppm count as one source (off_floor_as_one)."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors.floor import FloorTracker
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.groups import DEPTH_SOURCES, Group, Hit
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames


def _hit(source: str, weight: float) -> Hit:
    return Hit(source, PeoplePose(position=(0.0, 0.0, 2.0)), weight, np.array([0.0, 0.0, 2.0]))


def test_support_as_one_counts_the_named_sources_by_their_heaviest() -> None:
    group = Group([_hit("tabletop", 0.32), _hit("ppm", 0.3), _hit("face", 0.5)])
    assert group.support() == pytest.approx(1 - 0.68 * 0.7 * 0.5)
    assert group.support_as_one(DEPTH_SOURCES) == pytest.approx(1 - 0.68 * 0.5)
    assert Group([_hit("face", 0.5)]).support_as_one(DEPTH_SOURCES) == pytest.approx(0.5)
    assert Group([_hit("ppm", 0.3)]).support_as_one(DEPTH_SOURCES) == pytest.approx(0.3)


def _near(frame_positions: np.ndarray, where: np.ndarray) -> bool:
    return len(frame_positions) > 0 and bool(
        np.linalg.norm(frame_positions - where, axis=1).min() < 0.5
    )


# frame 0 of home seed 33: a sofa back near the camera and a cupboard leave no floor in view;
# tabletop and ppm both report the cupboard, each at off_floor_weight (noisy-OR 0.52)
CUPBOARD = np.array([-0.88, 0.3, 2.31])
# frame 0 of home seed 20, no floor in view either: a coat stand both report, and a person
# 1.9 m away whom face confirms
COAT_STAND = np.array([-1.5, 0.11, 2.94])
PERSON = np.array([-0.65, 0.14, 1.88])


@pytest.mark.parametrize(
    ("seed", "where", "off", "on"),
    [(33, CUPBOARD, True, False), (20, COAT_STAND, True, False), (20, PERSON, True, True)],
)
def test_without_a_floor_two_depth_detectors_are_one_source(
    seed: int, where: np.ndarray, off: bool, on: bool
) -> None:
    frame = next(iter(render_frames("home", 1, seed, 10.0))).to_frame()
    assert FloorTracker().floor(frame).plane is None  # no floor in view
    for as_one, want in ((False, off), (True, on)):
        frame.cache.clear()
        found = FusionDetector(FusionParams(off_floor_as_one=as_one)).detect(frame)
        assert _near(found.positions().reshape(-1, 3), where) is want, (seed, as_one)
