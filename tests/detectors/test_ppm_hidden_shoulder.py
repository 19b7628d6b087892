"""ppm's wall cut: a person against the wall with one shoulder behind someone nearer."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors.ppm import PpmDetector, PpmParams
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames


@pytest.fixture(scope="module")
def frame() -> Frame:
    # wall seed 44: a person 4.2 m away against the wall, their left shoulder behind a walker
    # 2.7 m away; cut from the wall, 0.22 m of shoulders are left, to the head's right
    return next(iter(render_frames("wall", 1, 44, 10.0))).to_frame()


def _found(frame: Frame, hidden_shoulder: bool) -> bool:
    person = frame_truth(frame).positions[0]
    poses = PpmDetector(PpmParams(hidden_shoulder=hidden_shoulder)).detect(frame).positions()
    return bool(len(poses) and np.linalg.norm(poses - person, axis=1).min() < 0.5)


def test_a_person_with_a_shoulder_behind_someone_nearer_is_found(frame: Frame) -> None:
    assert _found(frame, hidden_shoulder=True)


def test_without_the_option_both_shoulders_are_needed(frame: Frame) -> None:
    assert not _found(frame, hidden_shoulder=False)
