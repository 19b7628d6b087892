"""fusion's body outline: a head above shoulders at a person's height, from a blob's 3-D points.

People standing and seated have one; the issue's human-sized distractors (a coat rack, a
plant, a cupboard, a small robot), rendered by the synth package, do not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from family_scenes import person, render

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.domain import FrameDomain
from peoplepose.detectors.fusion.groups import Group, Hit
from peoplepose.detectors.fusion.outlines import body_limits, pedestal
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.shape import (
    BodyLimits,
    Outline,
    corner_fraction,
    front_fraction,
    outline,
)
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.poses import pose_from_mask
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames
from peoplepose.synth.bodies import Activity
from peoplepose.synth.furniture import Pieces, coat_rack, cupboard, plant, robot
from peoplepose.synth.meshes import rotation_z

SPOT = (0.3, 3.5)  # floor x (right), y (away), metres: where the person or the object stands
CAMERA_M = 1.3


def _limits() -> BodyLimits:
    return body_limits(FusionParams())


def _blob(frame: Frame, reach_m: float = 0.6) -> tuple[PeoplePose, Outline | None]:
    """The pixels whose points stand within ``reach_m`` of SPOT above the floor, as a
    detection, and their outline (its front, stem and corner measured too)."""
    plane = geo.ground_plane(frame)
    assert plane is not None
    points = frame.points().reshape(-1, 3)
    valid = np.isfinite(points).all(axis=1)
    xy, heights = floor_coordinates(np.where(valid[:, None], points, 0.0), plane)
    # the floor frame's origin is under the camera: SPOT is (right, forward) of it
    near = valid & (np.hypot(xy[:, 0] - SPOT[0], xy[:, 1] - SPOT[1]) <= reach_m)
    mask = (near & (heights > 0.05)).reshape(frame.shape)
    pose = pose_from_mask(frame, mask, (SPOT[0], 0.0, SPOT[1]), 1.0)
    return pose, outline(pose, frame, plane, front=True, stem=True, corner=True)


def _scene(extra: Pieces | None = None, activity: Activity | None = None) -> Frame:
    across = (SPOT[0] + 1.0, SPOT[1]) if activity is Activity.WALK else None  # walks across
    people = [] if activity is None else [person(1, SPOT[0], SPOT[1], activity, 1.72, across)]
    return render(people, CAMERA_M, -10.0, extra)[0]


@pytest.mark.parametrize("activity", [Activity.STAND, Activity.AWAY, Activity.SIT])
def test_a_person_has_a_persons_outline(activity: Activity) -> None:
    _, shape = _blob(_scene(activity=activity))
    assert shape is not None
    assert 0.1 <= shape.head_m <= 0.2, shape
    assert _limits().person(shape), shape


@pytest.mark.parametrize(
    "extra",
    [
        pytest.param(coat_rack(*SPOT, np.random.default_rng(0)), id="coat rack"),
        pytest.param(plant(*SPOT, 1.7), id="plant"),
        pytest.param(cupboard(*SPOT, 0.7, 1.8), id="cupboard"),
        pytest.param(robot(*SPOT, 1.3), id="robot"),
    ],
)
def test_a_human_sized_object_has_no_persons_outline(extra: Pieces) -> None:
    pose, shape = _blob(_scene(extra))
    assert pose.mask_pixels > 500  # the object is in view and its points are in the blob
    assert shape is not None
    assert not _limits().person(shape), shape


def test_limits_reject_a_top_out_of_human_height_and_an_unmeasured_head() -> None:
    limits = _limits()
    head = Outline(top_m=1.7, head_m=0.15, shoulders_m=0.4, points=2000)
    assert limits.person(head)
    assert not limits.person(Outline(0.8, 0.15, 0.4, 2000))  # a desk-high top
    assert not limits.person(Outline(1.7, float("nan"), 0.4, 2000))  # no head slice
    assert not limits.person(Outline(1.7, 0.15, 0.1, 2000))  # shoulders narrower than a head


def _found(frames: list[Frame], params: FusionParams, where: np.ndarray) -> int:
    """The frames (in order, one recording) on which fusion reports someone near ``where``."""
    fusion = FusionDetector(params)
    count = 0
    for frame in frames:
        frame.cache.clear()
        positions = fusion.detect(frame).positions().reshape(-1, 3)
        count += len(positions) > 0 and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)
    return count


# office family, seed 2: a person seated 4.4 m away and one walking 5.6-5.9 m away, cut from
# the desks by ppm alone; tabletop's blobs there hold the desks too, so its silence vetoed them
SEATED = np.array([2.18, -0.51, 4.43])
WALKER = np.array([-0.35, -0.42, 5.72])


def test_a_person_only_ppm_cuts_from_the_desks_is_kept_by_their_outline() -> None:
    frames = [f.to_frame() for f in render_frames("office", 3, 2, 10.0)]
    assert _found(frames, FusionParams(), SEATED) == 3
    assert _found(frames, FusionParams(), WALKER) == 3
    # without the outline (and without seated_heads, which proposes the seated one itself)
    alone = FusionParams(body_outline=False, seated_heads=False)
    assert _found(frames, alone, SEATED) == 0
    assert _found(frames, alone, WALKER) == 0


def test_the_flat_top_option_drops_a_cupboard_both_depth_detectors_report() -> None:
    frame = _scene(cupboard(*SPOT, 0.7, 1.8))
    where = np.array([0.3, -0.23, 3.24])  # the cupboard's front, as tabletop and ppm see it
    _, shape = _blob(frame)
    assert shape is not None and _limits().flat(shape)
    without_front = FusionParams(flat_front_weight=1.0)  # the flat front drops it (below)
    assert _found([frame], without_front, where) == 1  # off by default: real dark hair
    assert _found([frame], replace(without_front, flat_top_weight=0.5), where) == 0


def _pedestal(frame: Frame, pose: PeoplePose) -> bool:
    """``pedestal`` of a group holding one tabletop hit of ``pose``, by default parameters."""
    plane = geo.ground_plane(frame)
    assert plane is not None
    domain = FrameDomain.of(frame, 5.0, plane)
    group = Group([Hit("tabletop", pose, 0.8, np.asarray(pose.position))])
    return pedestal(frame, group, domain, plane, FusionParams())


@pytest.mark.parametrize(
    ("height_m", "sources"), [(1.2, "tabletop"), (1.4, "tabletop,ppm")], ids=["1.2 m", "1.4 m"]
)
def test_a_low_blob_topped_wider_than_a_head_on_a_narrow_column_is_not_reported(
    height_m: float, sources: str
) -> None:
    # the small robot: a 0.28 m head, a 0.4 m head box on a 0.24 m column
    frame = _scene(robot(*SPOT, height_m))
    pose, _ = _blob(frame)
    assert _pedestal(frame, pose)
    where = np.array([SPOT[0], 0.0, SPOT[1]])
    off = FusionDetector(FusionParams(pedestal_weight=1.0)).detect(frame)
    assert [p.attributes["sources"] for p in off.poses] == [sources]
    assert np.linalg.norm(off.positions().reshape(-1, 3)[0] - where) < 0.5
    frame.cache.clear()
    assert _found([frame], FusionParams(), where) == 0


def test_a_person_seated_or_standing_low_in_view_has_no_pedestal() -> None:
    for activity in (Activity.SIT, Activity.STAND):
        frame = _scene(activity=activity)
        pose, _ = _blob(frame)
        assert not _pedestal(frame, pose)
        assert _found([frame], FusionParams(), np.array(pose.position)) == 1


FRONT = FusionParams().flat_front_frac


@pytest.mark.parametrize("activity", [Activity.STAND, Activity.AWAY, Activity.WALK, Activity.SIT])
def test_a_persons_front_is_not_flat(activity: Activity) -> None:
    _, shape = _blob(_scene(activity=activity))
    assert shape is not None
    assert shape.front_frac < FRONT, shape
    assert shape.corner_frac < FRONT, shape  # nor on two faces at right angles


@pytest.mark.parametrize("x", [0.3, 0.6])  # facing the camera, its side a little in view
def test_a_cupboards_front_is_flat(x: float) -> None:
    frame = render([], CAMERA_M, -10.0, cupboard(x, SPOT[1], 0.7, 1.8))[0]
    plane = geo.ground_plane(frame)
    assert plane is not None
    points = frame.points().reshape(-1, 3)
    valid = np.isfinite(points).all(axis=1)
    xy, heights = floor_coordinates(np.where(valid[:, None], points, 0.0), plane)
    near = valid & (np.hypot(xy[:, 0] - x, xy[:, 1] - SPOT[1]) <= 0.6) & (heights > 0.05)
    pose = pose_from_mask(frame, near.reshape(frame.shape), (x, 0.0, SPOT[1]), 1.0)
    shape = outline(pose, frame, plane, front=True, stem=True)
    assert shape is not None
    assert shape.front_frac >= FRONT, shape
    assert _limits().plane([shape], [False], FRONT), shape


def test_front_fraction_of_a_plane_and_of_a_bodys_front() -> None:
    across = np.linspace(-0.35, 0.35, 400)
    wall = np.stack([across, 3.0 + 0.3 * across], axis=1)  # a vertical plane, at a slant
    assert front_fraction(wall, 3.0) == pytest.approx(1.0)
    # a chest seen from above: the front half of an ellipse 0.4 m wide and 0.25 m deep
    angle = np.linspace(0.0, np.pi, 400)
    chest = np.stack([0.2 * np.cos(angle), 3.0 - 0.125 * np.sin(angle)], axis=1)
    assert front_fraction(chest, 3.0) < FRONT
    assert np.isnan(front_fraction(wall[:5], 3.0))  # too few points to tell


def test_corner_fraction_of_a_boxs_edge_and_of_a_bodys_front() -> None:
    # two faces of a box seen across its vertical edge, turned 30 deg from the camera
    turn = np.radians(30.0)
    one = np.linspace(0.0, 0.5, 200)[:, None] * [np.cos(turn), np.sin(turn)]
    two = np.linspace(0.0, 0.4, 200)[:, None] * [-np.sin(turn), np.cos(turn)]
    edge = np.concatenate([one, two]) + np.array([0.0, 3.0])
    assert front_fraction(edge, 3.0) < FRONT  # neither face alone holds the front
    assert corner_fraction(edge, 3.0) == pytest.approx(1.0, abs=0.02)
    assert corner_fraction(one + np.array([0.0, 3.0]), 3.0) == pytest.approx(1.0)  # one face
    assert np.isnan(corner_fraction(edge[:5], 3.0))


def _turned_cupboard(angle_deg: float) -> Pieces:
    turn = rotation_z(np.radians(angle_deg))
    centre = np.array([SPOT[0], SPOT[1], 0.0])
    return [(m.transformed(turn, centre), s) for m, s in cupboard(0.0, 0.0, 0.7, 1.8)]


@pytest.mark.parametrize("angle", [20.0, 40.0, 60.0])
def test_a_turned_cupboards_two_faces_make_its_front_flat(angle: float) -> None:
    frame = _scene(_turned_cupboard(angle))
    plane = geo.ground_plane(frame)
    assert plane is not None
    pose, _ = _blob(frame)
    shape = outline(pose, frame, plane, front=True, corner=True)
    assert shape is not None
    assert shape.front_frac < FRONT <= shape.corner_frac, shape


# frame 0 of: home seed 5, a cupboard cut by the left side of the view, turned from the camera
# (one face holds 0.62-0.66 of its blobs' points, the two 0.95-0.98), which tabletop and ppm
# report; home seed 7, a person whose head is above the view (its front on two planes: 0.77-0.82
# of its points); border seed 16, a person cut by the left side, an arm beside the torso's
# edge (0.84-0.87: under corner_front_frac), found by both
@pytest.mark.parametrize(
    ("family", "seed", "where", "off", "on"),
    [
        ("home", 5, np.array([-2.09, 0.17, 4.35]), 1, 0),
        ("home", 7, np.array([0.88, -0.8, 3.24]), 1, 1),
        ("border", 16, np.array([-1.29, 0.57, 2.65]), 1, 1),
    ],
)
def test_corner_fronts_drop_a_turned_cupboard_and_keep_people(
    family: str, seed: int, where: np.ndarray, off: int, on: int
) -> None:
    frame = next(iter(render_frames(family, 1, seed, 10.0))).to_frame()
    assert _found([frame], FusionParams(corner_fronts=False), where) == off
    assert _found([frame], FusionParams(), where) == on


def test_a_plane_needs_a_flat_front_and_no_head_unless_cut_at_the_top() -> None:
    limits = _limits()
    face = Outline(top_m=1.8, head_m=0.7, shoulders_m=0.7, points=2000, front_frac=0.95)
    assert limits.plane([face], [False], FRONT)
    headed = replace(face, head_m=0.15)
    assert not limits.plane([headed], [False], FRONT)  # a head on top: not a plane's
    assert limits.plane([headed], [True], FRONT)  # cut at the top: the head may be the cut's
    relief = replace(face, front_frac=0.5)
    assert not limits.plane([relief], [False], FRONT)
    assert limits.plane([relief, face], [False, False], FRONT)  # one source's blob suffices
    assert not limits.plane([], [], FRONT)


def test_the_flat_front_drops_a_cupboard_and_keeps_a_person() -> None:
    frame = _scene(cupboard(*SPOT, 0.7, 1.8))
    where = np.array([0.3, -0.23, 3.24])
    assert _found([frame], FusionParams(), where) == 0
    assert _found([frame], FusionParams(flat_front_weight=1.0), where) == 1
    for activity in (Activity.STAND, Activity.AWAY, Activity.WALK):
        frame = _scene(activity=activity)
        assert _found([frame], FusionParams(), np.array([0.3, 0.0, 3.3])) == 1, activity


POLE_M = FusionParams().pole_max_m


@pytest.mark.parametrize("activity", [Activity.STAND, Activity.AWAY, Activity.WALK, Activity.SIT])
def test_a_persons_legs_are_no_pole(activity: Activity) -> None:
    _, shape = _blob(_scene(activity=activity))
    assert shape is not None
    assert not shape.stem_m < POLE_M, shape  # NaN (not in view) or a leg's width
    assert not _limits().pole([shape], POLE_M)


def test_a_coat_stand_stands_on_a_pole() -> None:
    # (the points within 0.6 m of a plant's stalk take in the mixed depths at its edges, which
    # tabletop's and ppm's blobs, cut at the depth edges, leave out: the plant is checked on
    # the home family's blobs below)
    _, shape = _blob(_scene(coat_rack(*SPOT, np.random.default_rng(0))))
    assert shape is not None
    assert shape.stem_m < POLE_M, shape
    assert _limits().pole([shape], POLE_M)


# home family, frame 0: seed 12, a coat stand ppm reports; seed 18, a plant ppm reports, its
# crown a head over shoulders
@pytest.mark.parametrize(
    ("seed", "where"),
    [(12, np.array([-0.43, -0.71, 3.18])), (18, np.array([2.12, -0.89, 4.28]))],
)
def test_the_pole_check_drops_a_coat_stand_and_a_plant_of_the_home_family(
    seed: int, where: np.ndarray
) -> None:
    frame = next(iter(render_frames("home", 1, seed, 10.0))).to_frame()
    assert _found([frame], FusionParams(pole_weight=1.0), where) == 1
    assert _found([frame], FusionParams(), where) == 0


def test_a_pole_needs_every_stem_measured_and_thin() -> None:
    limits = _limits()
    pole = Outline(top_m=1.8, head_m=0.1, shoulders_m=0.4, points=2000, stem_m=0.02)
    legs = replace(pole, stem_m=0.12)
    hidden = replace(pole, stem_m=float("nan"))  # legs behind furniture: not measured
    assert limits.pole([pole], POLE_M)
    assert limits.pole([pole, pole], POLE_M)
    assert not limits.pole([pole, legs], POLE_M)
    assert not limits.pole([pole, hidden], POLE_M)  # another source's blob holds more of it
    assert not limits.pole([hidden], POLE_M)
    assert not limits.pole([], POLE_M)
