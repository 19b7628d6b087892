"""fusion's seated heads beyond 6 m, out to the sensor's farthest reading (seated_max_depth_m):
the office family's back rows, where the Kinect's depth steps are 0.1-0.18 m but a head's
width and height still show."""

from __future__ import annotations

import numpy as np
import pytest
from family_scenes import person, render
from test_fusion_seated import _seated

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.synth import render_frames
from peoplepose.synth.bodies import Activity, chair
from peoplepose.synth.furniture import Pieces, coat_rack, office_desk, plant, robot

FAR_DESKS_Y = 5.8  # a desk row this far from the camera; its seats are 0.6 m behind it


def _far_desks() -> Pieces:
    """One row of office desks with monitors, FAR_DESKS_Y away."""
    pieces: Pieces = []
    for x in (-1.0, 1.0):
        pieces += office_desk(x, FAR_DESKS_Y, x - 0.2 * x)
    return pieces


@pytest.mark.parametrize(("camera_m", "pitch_deg"), [(1.2, -5.0), (2.3, -20.0)])
def test_people_seated_beyond_six_metres_are_proposed(camera_m: float, pitch_deg: float) -> None:
    people = [
        person(1, -1.0, FAR_DESKS_Y + 0.6, Activity.SIT),
        person(2, 1.0, FAR_DESKS_Y + 0.6, Activity.SIT),
    ]
    frame = render(people, camera_m, pitch_deg, extra=_far_desks())[0]
    assert frame.labels is not None
    found = np.array(_seated(frame)).reshape(-1, 3)
    assert len(found) and np.all(found[:, 2] > 6.0)
    on = {int(frame.labels[v, u]) for u, v in geo.points_to_pixels(frame, found)}
    assert on == {1, 2}  # every proposal on a person, each person proposed
    assert _seated(frame, seated_max_depth_m=6.0) == []


def test_empty_chairs_and_objects_beyond_six_metres_are_no_seated_people() -> None:
    extra = _far_desks()
    for x in (-1.0, 1.0):
        extra += chair(x, FAR_DESKS_Y + 0.6, np.pi, 0.45, (0.3, 0.3, 0.35))
    rng = np.random.default_rng(0)
    extra += coat_rack(-2.0, FAR_DESKS_Y + 1.5, rng) + plant(2.2, FAR_DESKS_Y + 1.8, 1.6)
    extra += robot(0.0, FAR_DESKS_Y + 1.9, 1.3)
    for camera_m, pitch_deg in ((1.2, -5.0), (2.3, -20.0)):
        frame = render([], camera_m, pitch_deg, extra=extra)[0]
        assert _seated(frame) == []


def test_fusion_finds_the_office_back_row_seated_over_six_metres_away() -> None:
    # office seed 15: three people seated 6.3-6.5 m away, a fifth to two fifths of each in view
    frame = next(iter(render_frames("office", 1, 15, 10.0))).to_frame()
    assert frame.ground_truth is not None
    far = [
        np.asarray(p.position)
        for p in frame.ground_truth.poses
        if p.attributes["activity"] == "sitting" and p.position[2] > 6.0
    ]
    assert len(far) == 3

    def found(params: FusionParams) -> int:
        poses = FusionDetector(params).detect(frame).poses
        places = np.array([p.position for p in poses]).reshape(-1, 3)
        return sum(bool(np.any(np.linalg.norm(places - f, axis=1) <= 0.5)) for f in far)

    assert found(FusionParams()) >= 2
    assert found(FusionParams(seated_max_depth_m=6.0)) == 0
