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
    # (the seated_join_pieces join of its pieces finds it without the rule as well)
    off = FusionParams(seated_hidden_shoulder=False, seated_join_pieces=False)
    off_found = FusionDetector(off).detect(frame)
    assert _near(off_found, truth[2]) == []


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


def test_a_far_head_cut_from_its_shoulders_by_the_depth_edges_is_joined_to_them() -> None:
    # seed 5, person 4, a walker 6.5 m away behind the desks: the Canny lines at the sides of
    # the far neck meet across it, so the head is a piece of its own, too small for a seated
    # head, over a body whose top is no head's; joined, head and shoulders are one person
    frame, truth = _office(5)
    near = _near(FusionDetector().detect(frame), truth[4])
    assert len(near) == 1
    assert SEATED in near[0].split(",")
    assert (
        _near(FusionDetector(FusionParams(seated_join_pieces=False)).detect(frame), truth[4]) == []
    )


def test_a_standing_top_with_shoulders_as_wide_as_the_head_is_found() -> None:
    # seed 16, person 3, standing 4.9 m away behind a row of desks and a monitor: the
    # shoulders in view are 1.1-1.2 x the head (one of them half behind the monitor); at the
    # seated ratio (1.2) the top is no person's
    frame, truth = _office(16)
    near = _near(FusionDetector().detect(frame), truth[3])
    assert len(near) == 1
    assert SEATED in near[0].split(",")
    seated_ratio = FusionParams(standing_shoulder_ratio=FusionParams().seated_shoulder_ratio)
    assert _near(FusionDetector(seated_ratio).detect(frame), truth[3]) == []
