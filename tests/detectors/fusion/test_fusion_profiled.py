"""ppm marks the profile it accepted a person on; fusion does not judge a group with a head and
one shoulder, the other hidden by someone nearer, by tabletop's silence."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion.detector import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.ppm import PpmDetector
from peoplepose.detectors.profile import PROFILE_CHECKED, PROFILE_ONE_SIDE
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames


def _frame(family: str, seed: int) -> Frame:
    return next(iter(render_frames(family, 1, seed, 10.0))).to_frame()


def test_ppm_marks_the_profile_a_person_was_accepted_on() -> None:
    # wall seed 44: a person 4.2 m away against the wall, cut from it, their left shoulder
    # behind a walker 2.7 m away (accepted on a head and one shoulder); the walker, in the
    # open, accepted on its box
    frame = _frame("wall", 44)
    truth = frame_truth(frame).positions
    profile = {}
    for pose in PpmDetector().detect(frame).poses:
        k = int(np.argmin(np.linalg.norm(truth - np.asarray(pose.position), axis=1)))
        profile[k] = pose.attributes.get("profile")
    assert profile[0] == PROFILE_ONE_SIDE
    assert len(profile) == 2 and None in profile.values()
    # wall seed 67: two people against the wall, one in full view (both shoulders)
    frame = _frame("wall", 67)
    whole = frame_truth(frame).positions[0]
    poses = PpmDetector().detect(frame).poses
    assert [
        p.attributes.get("profile") for p in poses if np.linalg.norm(p.position - whole) < 0.5
    ] == [PROFILE_CHECKED]


def _found(frame: Frame, params: FusionParams, where: np.ndarray) -> bool:
    positions = FusionDetector(params).detect(frame).positions().reshape(-1, 3)
    return bool(len(positions)) and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)


def test_tabletops_silence_does_not_drop_a_person_with_one_shoulder_hidden() -> None:
    # wall seed 67, frame 0: a person against the wall 3.3 m away, 0.42 of the body in view
    # (the rest behind a walker 2.2 m away); ppm cuts their head and one shoulder from the
    # wall, tabletop reports nothing there
    frame = _frame("wall", 67)
    person = frame_truth(frame).positions[1]
    ppm = [
        p for p in PpmDetector().detect(frame).poses if np.linalg.norm(p.position - person) < 0.5
    ]
    assert [p.attributes.get("profile") for p in ppm] == [PROFILE_ONE_SIDE]
    assert _found(frame, FusionParams(), person)
    frame.cache.clear()
    assert not _found(frame, FusionParams(one_shoulder_tabletop_blind=False), person)
