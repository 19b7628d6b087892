"""fusion's seated heads on office frames: a shoulder hidden by a monitor, and a desk merged with
the person seated behind it."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.seated import SEATED
from peoplepose.frame import Frame
from peoplepose.people import PeoplePoseList
from peoplepose.synth import render_frames

GATE_M = 0.5  # the scoring's gate


def _office(seed: int) -> tuple[Frame, dict[int, np.ndarray]]:
    """The first frame of an office recording (a tuning seed) and its people's places by id."""
    frame = next(iter(render_frames("office", 1, seed, 10.0))).to_frame()
    assert frame.ground_truth is not None
    truth = {
        int(p.attributes["person_id"]): np.asarray(p.position) for p in frame.ground_truth.poses
    }
    return frame, truth


def _near(found: PeoplePoseList, place: np.ndarray) -> list[str]:
    """The sources of each detection within the gate of ``place``."""
    return [
        p.attributes["sources"]
        for p in found.poses
        if np.linalg.norm(np.asarray(p.position) - place) <= GATE_M
    ]


def test_a_seated_person_whose_monitor_hides_one_shoulder_is_found() -> None:
    # seed 4, person 2, 4.6 m away: the head over a monitor whose edge hides the right
    # shoulder; the left one reaches past the head as half a pair of shoulders does
    frame, truth = _office(4)
    near = _near(FusionDetector().detect(frame), truth[2])
    assert len(near) == 1
    assert SEATED in near[0].split(",")
    off = FusionDetector(FusionParams(seated_hidden_shoulder=False)).detect(frame)
    assert _near(off, truth[2]) == []


def _alarms(found: PeoplePoseList, truth: dict[int, np.ndarray]) -> list[str]:
    """The sources of each detection farther than the gate from every true person."""
    places = np.array(list(truth.values()))
    return [
        p.attributes["sources"]
        for p in found.poses
        if np.linalg.norm(places - np.asarray(p.position), axis=1).min() > GATE_M
    ]


def test_a_desk_merged_with_the_person_seated_behind_it_is_no_person() -> None:
    # seed 28: a person seated 2.4 m away touches the desk in front in the image; tabletop's
    # blob of both has the person's outline and its middle on the desk, 0.6 m from the head
    frame, truth = _office(28)
    seated = min(truth.values(), key=lambda t: float(np.linalg.norm(t)))
    assert _alarms(FusionDetector(FusionParams(desk_merges=False)).detect(frame), truth) == [
        "tabletop"
    ]
    found = FusionDetector().detect(frame)
    assert _alarms(found, truth) == []
    assert len(_near(found, seated)) == 1
