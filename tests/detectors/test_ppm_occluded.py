"""ppm's occluded width: a standing person half hidden by something nearer the camera."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors.ppm import PpmDetector, PpmParams
from peoplepose.detectors.profile import PROFILE_ONE_SIDE
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames

# home seeds, camera 2.6-2.7 m up pitched down ~28 deg, a 1.56 m person 2.2-2.3 m away: 243's
# left half behind a cupboard 0.7 m away (readings), 380's behind one nearer than the sensor
# reaches (no readings); 0.26-0.27 m of the body's width is left, under min_width_m
SEEDS = (243, 380)


@pytest.fixture(scope="module", params=SEEDS)
def frame(request: pytest.FixtureRequest) -> Frame:
    return next(iter(render_frames("home", 1, request.param, 10.0))).to_frame()


def _near(frame: Frame, occluded_width: bool) -> list[dict[str, str]]:
    """The attributes of ppm's poses within 0.5 m of the frame's first true person."""
    person = frame_truth(frame).positions[0]
    found = PpmDetector(PpmParams(occluded_width=occluded_width)).detect(frame)
    return [
        p.attributes for p in found.poses if np.linalg.norm(np.asarray(p.position) - person) < 0.5
    ]


def test_a_person_half_hidden_by_something_nearer_is_found(frame: Frame) -> None:
    near = _near(frame, occluded_width=True)
    assert len(near) == 1
    assert near[0]["profile"] == PROFILE_ONE_SIDE
    assert float(near[0]["width_m"]) < 0.3  # the part in view, narrower than min_width_m


def test_without_the_option_the_half_body_is_too_narrow(frame: Frame) -> None:
    assert _near(frame, occluded_width=False) == []
