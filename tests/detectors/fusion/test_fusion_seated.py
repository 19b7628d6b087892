"""fusion's seated heads: people seated behind desks, shown only from the shoulders or the chin
up over the desk tops and monitors, which neither tabletop nor ppm proposes."""

from __future__ import annotations

import numpy as np
import pytest
from family_scenes import person, render

from peoplepose.detectors import describe_detectors
from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.depth import share_depth_work, subsampled
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.seated import SEATED, seated_found
from peoplepose.frame import Frame
from peoplepose.synth import render_frames
from peoplepose.synth.bodies import Activity, PersonSpec, chair
from peoplepose.synth.furniture import Pieces, coat_rack, cupboard, office_desk, plant, robot

DESKS_Y = 2.2  # the first desk row, metres from the camera; its seats are 0.6 m behind it


def _desks() -> Pieces:
    """Two rows of office desks (a front panel hides the legs under them) with monitors."""
    pieces: Pieces = []
    for y in (DESKS_Y, DESKS_Y + 2.0):
        for x in (-1.0, 1.0):
            pieces += office_desk(x, y, x - 0.2 * x)
    return pieces


def _seated(frame: Frame, **params: object) -> list[tuple[float, float, float]]:
    """The seated heads fusion proposes on one frame (its own floor, depth step, edges)."""
    fusion = FusionDetector(FusionParams(**params))  # type: ignore[arg-type]
    plane = geo.ground_plane(frame)
    assert plane is not None
    step = fusion.params.depth_step_px
    small = subsampled(frame, step)
    share_depth_work(frame, small, step, (30.0, 90.0))
    return [
        p.position for p in seated_found(frame, small, plane, fusion.params, (30.0, 90.0)).poses
    ]


def _office_frame() -> tuple[Frame, np.ndarray]:
    """Office seed 5's first frame and the place of its seated person 2.4 m away, whom only
    the head and shoulders over a monitor show (16 % of the body; both depth detectors miss)."""
    frame = next(iter(render_frames("office", 1, 5, 10.0))).to_frame()
    assert frame.ground_truth is not None
    seated = [
        np.asarray(p.position)
        for p in frame.ground_truth.poses
        if p.attributes["activity"] == "sitting" and float(p.attributes["distance_m"]) < 3.0
    ]
    assert len(seated) == 1
    return frame, seated[0]


def test_a_person_seated_behind_a_monitor_in_an_office_frame_is_found() -> None:
    frame, place = _office_frame()
    found = FusionDetector().detect(frame)
    near = [p for p in found.poses if np.linalg.norm(np.asarray(p.position) - place) <= 0.5]
    assert len(near) == 1
    assert SEATED in near[0].attributes["sources"].split(",")
    off = FusionDetector(FusionParams(seated_heads=False)).detect(frame)
    assert all(np.linalg.norm(np.asarray(p.position) - place) > 0.5 for p in off.poses)


@pytest.mark.parametrize(("camera_m", "pitch_deg"), [(1.2, -5.0), (2.3, -30.0)])
def test_people_seated_behind_desks_with_screens_are_proposed(
    camera_m: float, pitch_deg: float
) -> None:
    people = [
        person(1, -1.0, DESKS_Y + 0.6, Activity.SIT),
        person(2, 1.0, DESKS_Y + 0.6, Activity.SIT),
    ]
    frame = render(people, camera_m, pitch_deg, extra=_desks())[0]
    assert frame.labels is not None
    found = _seated(frame)
    # each proposal stands on its person's pixels (the head over the monitor), one a person
    on = sorted(int(frame.labels[v, u]) for u, v in geo.points_to_pixels(frame, np.array(found)))
    assert on == [1, 2]


def test_empty_chairs_and_human_sized_objects_behind_desks_are_no_seated_people() -> None:
    extra = _desks()
    for x in (-1.0, 1.0):
        extra += chair(x, DESKS_Y + 0.6, np.pi, 0.45, (0.3, 0.3, 0.35))
    rng = np.random.default_rng(0)
    extra += coat_rack(-2.0, 4.5, rng) + plant(2.2, 4.8, 1.6) + robot(0.0, 5.2, 1.3)
    for camera_m, pitch_deg in ((1.2, -5.0), (2.3, -30.0)):
        frame = render([], camera_m, pitch_deg, extra=extra)[0]
        assert _seated(frame) == []


@pytest.mark.parametrize(("camera_m", "pitch_deg"), [(1.2, -5.0), (2.3, -20.0)])
def test_people_standing_behind_desks_are_proposed_by_their_upper_bodies(
    camera_m: float, pitch_deg: float
) -> None:
    # standing 0.3 m behind the second row's desks (they hide the legs), and one in the aisle
    back = DESKS_Y + 2.0 + 0.65
    people = [
        person(1, -1.1, back, Activity.STAND, 1.7),
        person(2, 0.9, back, Activity.STAND, 1.8),
        person(3, 0.0, DESKS_Y + 1.0, Activity.STAND, 1.75),
    ]
    frame = render(people, camera_m, pitch_deg, extra=_desks())[0]
    assert frame.labels is not None
    found = np.array(_seated(frame)).reshape(-1, 3)
    on = sorted(int(frame.labels[v, u]) for u, v in geo.points_to_pixels(frame, found))
    assert on == [1, 2]  # the body in full view goes on below the desk tops: not proposed
    assert _seated(frame, standing_behind=False) == []


def test_objects_as_tall_as_people_behind_desks_are_no_standing_people() -> None:
    rng = np.random.default_rng(1)
    back = DESKS_Y + 2.0 + 0.65
    extra = _desks() + coat_rack(-1.1, back, rng) + plant(0.9, back, 1.8)
    extra += cupboard(2.5, back + 0.3, 0.6, 1.9)
    for camera_m, pitch_deg in ((1.2, -5.0), (2.3, -20.0)):
        frame = render([], camera_m, pitch_deg, extra=extra)[0]
        assert _seated(frame) == []


def test_the_seated_options_are_listed() -> None:
    listing = describe_detectors()
    names = ("seated_heads", "rel_seated", "desk_m", "seated_top_min_m", "seated_max_depth_m")
    for name in (*names, "standing_behind", "standing_heads"):
        assert name in listing


def test_an_upper_body_a_ppm_person_stands_for_is_not_reported_again() -> None:
    # the demo's crowd (seed 2), frame 4: a walker whose middle a nearer person hides shows
    # its upper body over that person and its legs below; a depth detector stands for it
    frame = list(render_frames("crowd", 5, 2, 30.0))[4].to_frame()
    assert frame.ground_truth is not None
    truth = np.array([p.position for p in frame.ground_truth.poses])
    upper = [
        np.asarray(p)
        for p in _seated(frame)
        if np.linalg.norm(truth - np.asarray(p), axis=1).min() > 0.5
    ]
    assert len(upper) == 1  # the seated pass alone proposes it, off every true person
    found = FusionDetector().detect(frame)
    assert all(np.linalg.norm(np.asarray(p.position) - upper[0]) > 0.25 for p in found.poses)


def _behind_cupboard(people: list[PersonSpec], extra: Pieces | None = None) -> Frame:
    """A living room seen from 1.0 m: a cupboard 1.25 m high 1.5 m away, which hides all but
    the top 0.2 m of a 1.8 m body 3 m away (its head; the shoulders below the cupboard's edge)."""
    return render(people, 1.0, -5.0, extra=cupboard(0.0, 1.5, 1.2, 1.25) + (extra or []))[0]


def test_a_head_alone_over_a_cupboard_is_a_standing_person() -> None:
    frame = _behind_cupboard([person(1, 0.15, 3.0, Activity.STAND, 1.8)])
    assert frame.labels is not None
    found = np.array(_seated(frame)).reshape(-1, 3)
    on = [int(frame.labels[v, u]) for u, v in geo.points_to_pixels(frame, found)]
    assert on == [1]
    assert _seated(frame, standing_heads=False) == []


def test_tops_of_objects_over_a_cupboard_are_no_heads() -> None:
    rng = np.random.default_rng(2)
    extra = coat_rack(-0.3, 3.0, rng) + plant(0.3, 3.2, 1.8) + robot(0.0, 3.6, 1.5)
    assert _seated(_behind_cupboard([], extra)) == []


def test_a_strip_of_cupboard_beside_a_nearer_head_is_no_head() -> None:
    # home seed 26, frame 2: 5 cm of a cupboard's edge 3.2 m away shows beside the head of a
    # person 2.2 m away, as narrow as a head and over that person's shoulder (nearer)
    frame = list(render_frames("home", 3, 26, 10.0))[2].to_frame()
    strip = np.array([-0.34, -1.05, 3.21])
    assert all(np.linalg.norm(np.asarray(p) - strip) > 0.3 for p in _seated(frame))


def test_a_person_whose_head_alone_shows_over_a_cupboard_in_a_home_frame_is_found() -> None:
    # home seed 49, frame 0: a walker 3 m away behind the near cupboard, 17 % in view
    frame = next(iter(render_frames("home", 1, 49, 10.0))).to_frame()
    assert frame.ground_truth is not None
    hidden = [
        np.asarray(p.position)
        for p in frame.ground_truth.poses
        if float(p.attributes["visible_fraction"]) < 0.3
    ]
    assert len(hidden) == 1

    def near(params: FusionParams) -> int:
        found = FusionDetector(params).detect(frame)
        return sum(np.linalg.norm(np.asarray(p.position) - hidden[0]) <= 0.5 for p in found.poses)

    assert near(FusionParams()) == 1
    assert near(FusionParams(standing_heads=False)) == 0


def test_a_blob_cut_by_the_side_and_shorter_than_a_head_slice_is_no_seated_head() -> None:
    # home seed 42, frame 1: 0.08 m of something 3 m away, cut by the right side of the view,
    # as wide as a head at a seated head's height
    frame = list(render_frames("home", 3, 42, 10.0))[1].to_frame()
    cut = np.array([1.73, -0.77, 2.97])

    def near(**params: object) -> int:
        return sum(np.linalg.norm(np.asarray(p) - cut) <= 0.3 for p in _seated(frame, **params))

    assert near(seated_side_span=False) == 1
    assert near() == 0


def test_a_seated_head_cut_by_the_side_of_an_office_frame_is_still_proposed() -> None:
    # office seed 3, frame 0: a seated person 4.6 m away whose head and shoulder show at the
    # right side of the view (0.2 m of them down the image)
    frame = next(iter(render_frames("office", 1, 3, 10.0))).to_frame()
    head = np.array([2.67, -0.43, 4.57])
    assert any(np.linalg.norm(np.asarray(p) - head) <= 0.3 for p in _seated(frame))


def test_a_seated_head_far_off_in_an_office_frame_is_measured() -> None:
    # office seed 94, frame 0: a person seated 6.7 m away, the head 2-3 samples wide on the
    # sub-sampled depth (rows of 2 samples leave 3-pixel layers unmeasured: no head width)
    frame = next(iter(render_frames("office", 1, 94, 10.0))).to_frame()
    head = np.array([2.29, 0.18, 6.67])

    def near(**params: object) -> int:
        return sum(np.linalg.norm(np.asarray(p) - head) <= 0.3 for p in _seated(frame, **params))

    assert near(seated_far_heads=False) == 0
    assert near() == 1
