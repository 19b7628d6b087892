"""Fusion's near cut: a depth blob reaching the sensor's nearest reading goes on nearer, unseen
(an armrest or a sideboard by the camera), so tabletop's and ppm's reports of it weigh 0."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.domain import cut_near, nearest_m
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames


def _pose(depth_m: np.ndarray) -> PeoplePose:
    user = np.ones(depth_m.shape, np.uint8)
    return PeoplePose(position=(0.0, 0.0, float(np.nanmedian(depth_m))), depth=depth_m, user=user)


def test_a_blob_is_cut_when_its_nearest_points_are_at_the_sensors_range() -> None:
    p = FusionParams()
    receding = np.linspace(0.5, 0.75, 40 * 30, dtype=np.float32).reshape(40, 30)  # a box's side
    assert abs(nearest_m(_pose(receding)) - 0.505) < 0.01
    assert cut_near(_pose(receding), p)
    person = np.full((40, 30), 0.9, np.float32)  # a chest 0.9 m away
    person[:5] = np.nan  # lost pixels do not count as near
    assert not cut_near(_pose(person), p)
    assert not cut_near(_pose(receding), FusionParams(near_range_m=0.0, near_cut_m=0.0))


def _near_and_found(params: FusionParams) -> tuple[int, int]:
    """Over home seed 3 (3 frames): fusion's reports nearer than 0.7 m, and true people found."""
    fusion = FusionDetector(params)
    near = found = 0
    for synth in render_frames("home", 3, 3, 10.0):
        frame = synth.to_frame()
        positions = fusion.detect(frame).positions().reshape(-1, 3)
        near += int((positions[:, 2] < 0.7).sum())
        truth = frame_truth(frame)
        assert truth is not None
        for person in truth.positions:
            found += bool(len(positions)) and bool(
                np.linalg.norm(positions - person, axis=1).min() <= 0.5
            )
    return near, found


def test_the_armrest_by_the_camera_is_no_person_and_the_people_stay_found() -> None:
    # home family, seed 3: a sideboard 0.2-0.45 m from the camera, read from 0.5 m on
    near, found = _near_and_found(FusionParams())
    off_near, off_found = _near_and_found(FusionParams(near_range_m=0.0, near_cut_m=0.0))
    assert off_near == 3  # without the cut, tabletop's blob of it is reported in every frame
    assert near == 0
    assert found == off_found >= 6  # both people in every frame
