"""ppm's options beyond the paper, each on a scene the paper's ppm gets wrong: a wall whose top
is out of view, cupboards against a wall (no person-shaped strips), a person crossing the view
side-on, a person cut by the image's side, a short person seated behind a desk."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from family_scenes import desk_rows, person, render
from test_ppm_walls import WALL_Y, against

from peoplepose.detectors import describe_detectors, make_detector
from peoplepose.frame import Frame
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import synth_frame
from peoplepose.synth.bodies import Activity
from peoplepose.synth.furniture import cupboard, table

ALL = {"cut_walls": True, "side_on_width_m": 0.15, "border_width": True, "seated_pass": True}
PAPER = {"cut_walls": False, "side_on_width_m": 0.0, "border_width": False}


def scores(frame: Frame, **params: object) -> tuple[int, int, int]:
    """(tp, fp, fn) of ppm with ``params`` on one frame, gate 0.5 m."""
    truth = frame_truth(frame)
    positions = np.zeros((0, 3)) if truth is None else truth.positions
    found = make_detector("ppm", **params).detect(frame).positions()
    score = score_frame(positions, found, 0.5)
    return score.tp, score.fp, score.fn


@pytest.mark.parametrize(("x", "gap_m"), [(0.0, 0.05), (0.7, 0.08)])
def test_a_person_against_a_wall_whose_top_is_out_of_view_is_cut_from_it(
    x: float, gap_m: float
) -> None:
    # camera 1 m high pitched down 8 deg: the view's top edge meets the wall at ~1.9 m, so
    # no point is above anyone; the wall seen at the image's top edge is the backdrop
    frame = render([replace(against(1, x, gap_m), height=1.6)], 1.0, -8.0, room_m=(6.0, WALL_Y))
    assert scores(frame[0], **PAPER) == (0, 0, 1)
    assert scores(frame[0]) == (1, 0, 0)


def test_a_person_by_a_corridor_wall_with_the_ceiling_behind_them_is_cut_from_it() -> None:
    # the corridor's end is beyond the sensor's range and the side wall behind the near
    # person is hidden by them: over their head only the ceiling is seen (corridor seed 13,
    # neither a tuning nor a validation seed)
    frame = synth_frame("corridor", 13, 0)
    assert scores(frame, **PAPER) == (1, 0, 1)
    assert scores(frame) == (2, 0, 0)


def test_a_person_by_a_corridor_wall_keeps_their_body_under_the_ceiling() -> None:
    # corridor seed 23 (neither a tuning nor a validation seed): the far person shares the
    # side wall's group; the ceiling over them is at their own range, so taken for the wall's
    # range it cut their body away
    assert scores(synth_frame("corridor", 23, 0)) == (2, 0, 0)


def test_cupboards_against_a_wall_are_not_cut_into_people() -> None:
    # the uc3m failure of the first wall cut: strips of a cupboard in front of a wall, each
    # person-sized; they have no head-and-shoulders profile
    cupboards = cupboard(-0.9, WALL_Y - 0.28, 1.0, 1.9) + cupboard(0.9, WALL_Y - 0.28, 1.0, 1.9)
    for height, pitch in ((1.0, 0.0), (1.6, -12.0)):
        frame = render([], height, pitch, extra=cupboards, room_m=(6.0, WALL_Y))[0]
        assert scores(frame, cut_walls=True) == (0, 0, 0)
        assert scores(frame, **ALL) == (0, 0, 0)


def test_a_person_crossing_side_on_is_found_with_side_on_width() -> None:
    crossing = person(1, -1.0, 3.0, Activity.WALK, to=(2.0, 3.0))
    frame = render([crossing], 1.0, 0.0)[0]
    assert scores(frame, **PAPER) == (0, 0, 1)  # 0.2 m wide across the view: < min_width_m
    assert scores(frame) == (1, 0, 0)


def test_a_person_cut_by_the_image_side_is_found_with_border_width() -> None:
    frame = render([person(1, -1.4, 2.5)], 1.0, 0.0)[0]
    assert scores(frame, **PAPER) == (0, 0, 1)
    assert scores(frame) == (1, 0, 0)


def test_a_cupboard_seen_edge_on_at_the_image_side_is_no_person_cut_by_it() -> None:
    # its side runs 0.55 m along the view: deeper than a slice of a body (the demo's lab)
    frame = render([], 1.0, 0.0, extra=cupboard(-2.55, 4.3, 0.6, 1.95))[0]
    assert scores(frame, border_width=True) == (0, 0, 0)


@pytest.mark.parametrize("camera_m", [1.0, 1.6])
def test_a_short_person_seated_behind_a_desk_is_found_with_seated_pass(camera_m: float) -> None:
    seated = person(1, 0.0, 2.9, Activity.SIT, height=1.55)  # head top ~1.15 m
    frame = render([seated], camera_m, -10.0, extra=table(0.0, 2.5, 1.8, 0.7, 0.75))[0]
    assert scores(frame, **PAPER) == (0, 0, 1)
    assert scores(frame, seated_pass=True) == (1, 0, 0)


def test_desks_with_screens_and_no_one_give_no_seated_people() -> None:
    frame = render([], 1.0, -10.0, extra=desk_rows(2, 2.0))[0]
    assert scores(frame, **ALL) == (0, 0, 0)


def test_the_options_are_listed() -> None:
    listing = describe_detectors()
    for name in ("side_on_width_m", "border_width", "seated_pass", "desk_height_m"):
        assert name in listing


def test_the_body_cuts_are_the_defaults_and_the_listing_names_the_papers_settings() -> None:
    p = make_detector("ppm").params
    assert (p.cut_walls, p.border_width, p.side_on_width_m, p.seated_pass) == (
        True,
        True,
        0.15,
        False,
    )
    assert "cut_walls=false, border_width=false, side_on_width_m=0" in describe_detectors()
