"""ppm with cut_walls keeps a person standing against a wall apart from the wall (the wall
reaches higher than anyone); without it (the paper) the person is part of the wall's group."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from family_scenes import person, render

from peoplepose.detectors import describe_detectors, make_detector
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import synth_frame
from peoplepose.synth.bodies import PersonSpec
from peoplepose.synth.crowds import _back_y

WALL_Y = 4.0  # the back wall's face, metres from the camera


def against(pid: int, x: float, gap_m: float) -> PersonSpec:
    """A person standing with their back ``gap_m`` in front of the back wall."""
    spec = person(pid, x, WALL_Y - 0.3)
    for _ in range(3):
        y = spec.a[1] + (WALL_Y - gap_m - _back_y(spec))
        spec = replace(spec, a=(x, y), b=(x, y))
    return spec


@pytest.fixture(scope="module")
def frames() -> list:
    """Two people 3-8 cm in front of the back wall, from a level and a raised camera."""
    people = [against(1, -0.8, 0.03), against(2, 0.7, 0.08)]
    return [
        render(people, 1.0, 0.0, room_m=(6.0, WALL_Y))[0],
        render(people, 1.6, -12.0, room_m=(6.0, WALL_Y))[0],
    ]


def test_people_against_a_wall_are_found_by_ppm_cutting_walls(frames: list) -> None:
    for frame in frames:
        truth = frame_truth(frame)
        assert truth is not None and len(truth.positions) == 2
        found = make_detector("ppm", cut_walls=True).detect(frame).positions()
        score = score_frame(truth.positions, found, 0.5)
        assert (score.tp, score.fp, score.fn) == (2, 0, 0)
        assert np.all(np.abs(found[:, 2] - WALL_Y) > 0.15)  # in front of the wall, not on it


def test_the_papers_ppm_merges_them_with_the_wall(frames: list) -> None:
    paper = make_detector("ppm", cut_walls=False)
    for frame in frames:
        truth = frame_truth(frame)
        assert truth is not None
        score = score_frame(truth.positions, paper.detect(frame).positions(), 0.5)
        assert score.tp == 0


def test_the_wall_option_is_listed_with_its_default() -> None:
    listing = describe_detectors()
    assert "cut_walls" in listing and "wall_height_m" in listing


def test_a_person_4_8_m_away_a_few_cm_in_front_of_a_wall_5_m_away_is_found() -> None:
    # at 5 m the sensor's depth spread (0.16 m) is half a body's depth: the wall's cells took
    # the body with them; only the points within the spread of the wall's range go now
    for gap, height, pitch in ((0.03, 1.0, 0.0), (0.08, 1.3, -8.0)):
        _assert_found_before_wall(0.3, 5.0, gap, height, pitch)


def test_a_person_6_m_away_a_few_cm_in_front_of_a_wall_is_found() -> None:
    # at 6 m one reading's spread (0.23 m) is a body's depth: only a point's neighbours, whose
    # mean has a third of a reading's noise, leave the body's front standing
    for gap, height, pitch in ((0.05, 1.0, 0.0), (0.08, 2.2, -20.0)):
        _assert_found_before_wall(-0.4, 6.3, gap, height, pitch)


def test_a_short_person_6_5_m_away_keeps_their_head_before_the_wall() -> None:
    # their head is a disparity step (0.13 m) before the wall: the neighbours' median, which
    # keeps half a step of rounding, cut it and the shoulders' edges away (found by neither)
    for x, gap, height, pitch, tall in ((-0.4, 0.05, 1.0, 0.0, 1.55), (0.5, 0.08, 1.6, -10.0, 1.6)):
        _assert_found_before_wall(x, 6.6, gap, height, pitch, tall)


def test_a_person_whose_head_the_top_edge_cuts_is_not_taken_for_the_wall() -> None:
    # wall seed 29 (of the tuning seeds 0-49 the wall cut was measured on): a camera 0.95 m
    # high pitched down 10 deg sees no wall above anyone and cuts the head at the top edge;
    # taken for the wall's range there, it cut the body's middle columns away
    frame = synth_frame("wall", 29, 0)
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 1
    found = make_detector("ppm").detect(frame).positions()
    score = score_frame(truth.positions, found, 0.5)
    assert (score.tp, score.fp, score.fn) == (1, 0, 0)


def _assert_found_before_wall(
    x: float, far_wall: float, gap: float, height: float, pitch: float, tall: float = 0.0
) -> None:
    """One person at ``x`` (``tall`` m tall, or the default person's height) whose back is
    ``gap`` m before a wall ``far_wall`` m away, seen from ``height`` m at ``pitch`` deg:
    ppm with its wall cut finds them and nothing else."""
    spec = person(1, x, far_wall - 0.3)
    if tall:
        spec = replace(spec, height=tall)
    for _ in range(3):
        y = spec.a[1] + (far_wall - gap - _back_y(spec))
        spec = replace(spec, a=(x, y), b=(x, y))
    frame = render([spec], height, pitch, room_m=(6.0, far_wall))[0]
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 1
    found = make_detector("ppm", cut_walls=True).detect(frame).positions()
    score = score_frame(truth.positions, found, 0.5)
    assert (score.tp, score.fp, score.fn) == (1, 0, 0)
