"""fusion's slices at the sides of the view: a person whose head and torso are beyond the image
side, only an arm and a leg in view."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from peoplepose.assignment import match
from peoplepose.detectors.floor import FloorTracker
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.domain import FrameDomain
from peoplepose.detectors.fusion.groups import Hit, group_hits
from peoplepose.detectors.fusion.sides import SliceLimits, side_cut_ppm, side_slices
from peoplepose.detectors.tabletop import TabletopParams
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames
from peoplepose.synth.truth import GROUP_SLOT

LIMITS = SliceLimits(reach_m=0.5, min_top_m=1.0, max_top_m=2.2, max_extent_m=1.4, max_depth_m=4.75)


@pytest.fixture(scope="module")
def arm_and_leg() -> Frame:
    """The first frame of the groups family's seed 18: six people walking abreast about 3 m
    away; the rightmost (slot 0) is cut by the image side down to an arm and a leg (under
    a third of the body in view, head and torso beyond the side)."""
    return next(iter(render_frames("groups", 1, 18, 10.0))).to_frame()


def _cut_person(frame: Frame) -> np.ndarray:
    truth = frame_truth(frame)
    assert truth is not None and frame.ground_truth is not None
    (k,) = [i for i, p in enumerate(frame.ground_truth.poses) if p.attributes[GROUP_SLOT] == "0"]
    assert float(frame.ground_truth.poses[k].attributes["visible_fraction"]) <= 0.31
    return np.asarray(truth.positions[k])


def _paired(frame: Frame, params: FusionParams) -> tuple[set[int], int, int]:
    """The truth indices fusion pairs (gate 0.5 m), its detections and the true people."""
    truth = frame_truth(frame)
    assert truth is not None
    found = FusionDetector(params).detect(frame).positions().reshape(-1, 3)
    pairs = match(truth.positions, found, 0.5).pairs
    return {int(t) for t, _ in pairs}, len(found), len(truth.positions)


def _least_in_view(frame: Frame, below: float) -> int:
    """The index of the frame's person least in view, asserted to show under ``below``."""
    assert frame.ground_truth is not None
    seen = [float(p.attributes["visible_fraction"]) for p in frame.ground_truth.poses]
    k = int(np.argmin(seen))
    assert seen[k] < below
    return k


def _found_only_with(frame: Frame, k: int, off: FusionParams) -> tuple[int, int, int]:
    """Asserts that the defaults find everyone and ``off`` everyone but person ``k``; returns
    the detections with the defaults, with ``off`` and the true people."""
    found, n_with, people = _paired(frame, FusionParams())
    without, n_without, _ = _paired(frame, off)
    assert found == set(range(people)) == without | {k}
    return n_with, n_without, people


def test_the_arm_and_leg_at_the_side_are_a_person_and_nothing_else_is_added(
    arm_and_leg: Frame,
) -> None:
    cut = _cut_person(arm_and_leg)
    truth = frame_truth(arm_and_leg)
    assert truth is not None
    k = int(np.flatnonzero((truth.positions == cut).all(axis=1))[0])
    with_slices, n_with, _ = _paired(arm_and_leg, FusionParams())
    without, n_without, _ = _paired(arm_and_leg, FusionParams(side_slices=False))
    assert k in with_slices and k not in without
    assert with_slices == without | {k}
    assert n_with == n_without + 1 == len(with_slices)  # every detection is someone


def _slices(frame: Frame, table: TabletopParams, limits: SliceLimits) -> list[PeoplePose]:
    plane = FloorTracker().floor(frame).plane
    assert plane is not None
    return side_slices(frame, plane, table, limits, 20)


def test_the_slice_stands_where_the_visible_part_of_the_person_is(arm_and_leg: Frame) -> None:
    slices = _slices(arm_and_leg, TabletopParams(), LIMITS)
    cut = _cut_person(arm_and_leg)
    gaps = [float(np.linalg.norm(np.asarray(s.position) - cut)) for s in slices]
    assert len(slices) == 1 and gaps[0] < 0.1
    assert 1.0 <= float(slices[0].attributes["height_m"]) <= 1.5  # an arm's top, no head


def test_a_slice_below_a_shoulder_or_cut_by_the_clamp_is_no_person(arm_and_leg: Frame) -> None:
    assert _slices(arm_and_leg, TabletopParams(), replace(LIMITS, min_top_m=1.5)) == []
    cut_z = float(_cut_person(arm_and_leg)[2])
    clamped = replace(LIMITS, max_depth_m=cut_z)  # its pieces reach past this depth
    assert _slices(arm_and_leg, TabletopParams(), clamped) == []


def test_hits_of_a_source_alone_start_their_own_groups() -> None:
    near = [Hit("tabletop", PeoplePose((0.0, 0.0, 3.0)), 0.8, np.array([0.0, 0.0, 3.0]))]
    side = [Hit("side", PeoplePose((0.3, 0.0, 3.0)), 0.75, np.array([0.3, 0.0, 3.0]))]
    assert len(group_hits([near, side], 0.5)) == 1
    assert len(group_hits([near, side], 0.5, alone=("side",))) == 2


def test_a_seated_head_on_the_slice_is_part_of_it_not_of_the_neighbour() -> None:
    """Seed 11's first frame: the rightmost of six walking abreast 3.3 m away shows an arm and
    a leg; the arm's top passes for a seated head, 0.1 m from the slice over the floor and
    0.45 m from the neighbour's centre."""
    frame = next(iter(render_frames("groups", 1, 11, 10.0))).to_frame()
    cut = _cut_person(frame)
    truth = frame_truth(frame)
    assert truth is not None
    k = int(np.flatnonzero((truth.positions == cut).all(axis=1))[0])
    paired, found, people = _paired(frame, FusionParams())
    assert paired == set(range(people)) and found == people
    without, _, _ = _paired(frame, FusionParams(side_slices=False))
    assert k not in without


LEGS = replace(LIMITS, leg_top_m=0.45, foot_m=0.15)


def test_a_leg_alone_at_the_side_is_a_person() -> None:
    """Seed 20's first frame: the leftmost of five walking abreast 3.2 m away shows only a
    leg at the image side (7 % of the body), from its foot on the floor to 0.5 m."""
    frame = next(iter(render_frames("groups", 1, 20, 10.0))).to_frame()
    cut = _cut_person(frame)
    assert _slices(frame, TabletopParams(), LIMITS) == []  # under a shoulder
    (leg,) = _slices(frame, TabletopParams(), LEGS)
    assert float(np.linalg.norm(np.asarray(leg.position) - cut)) < 0.1
    assert float(leg.attributes["height_m"]) < 1.0
    truth = frame_truth(frame)
    assert truth is not None
    k = int(np.flatnonzero((truth.positions == cut).all(axis=1))[0])
    with_legs, n_with, _ = _paired(frame, FusionParams())
    without, n_without, _ = _paired(frame, FusionParams(side_foot_m=0.0))
    assert k in with_legs and with_legs == without | {k}
    assert n_with == n_without + 1 == len(with_legs)


def test_a_chair_at_the_side_is_no_leg() -> None:
    """Office seed 29's first frame: a chair cut by the right image side, its seat 0.25-0.66 m
    over the floor on legs the depth edges lose, is not taken for a leg."""
    frame = next(iter(render_frames("office", 1, 29, 10.0))).to_frame()
    table = TabletopParams()
    assert _slices(frame, table, LEGS) == _slices(frame, table, LIMITS)
    loose = replace(LEGS, foot_m=0.3)  # a chair's seat, if a foot could stand that high
    assert len(_slices(frame, table, loose)) > len(_slices(frame, table, LEGS))


def test_ppm_cut_by_the_side_is_a_person_without_tabletop() -> None:
    """Border seed 17's first frame: a person 2 m away cut by the left image side (17 % in
    view, an arm and a leg apart) is one ppm cluster; tabletop's blobs there are too small."""
    frame = next(iter(render_frames("border", 1, 17, 10.0))).to_frame()
    k = _least_in_view(frame, 0.2)
    n_with, _, people = _found_only_with(frame, k, FusionParams(side_ppm=False))
    assert n_with == people


def _ppm(box: tuple[int, int, int, int], z: float, width: float, thickness: float) -> Hit:
    x, y, w, h = box
    attributes = {"width_m": str(width), "thickness_m": str(thickness)}
    user = np.ones((h, w), np.uint8)
    pose = PeoplePose((0.0, 0.0, z), user=user, offset_x=x, offset_y=y, attributes=attributes)
    return Hit("ppm", pose, 0.75, np.array([0.0, 0.0, z]))


def test_only_a_ppm_cluster_shaped_like_a_slice_at_the_side_drops_tabletops_veto() -> None:
    domain = FrameDomain(True, 0.5, 640, 480, 5.0, np.array([0.0, 1.0, 0.0]), (8, 0, 640, 480))
    p = FusionParams()
    assert side_cut_ppm([_ppm((8, 180, 30, 80), 2.0, 0.06, 0.1)], domain, p)  # an arm, a leg
    assert not side_cut_ppm([_ppm((100, 180, 30, 80), 2.0, 0.06, 0.1)], domain, p)  # in view
    assert not side_cut_ppm([_ppm((8, 180, 30, 80), 2.0, 0.04, 0.05)], domain, p)  # a pole
    assert not side_cut_ppm([_ppm((8, 180, 30, 80), 2.0, 0.45, 0.3)], domain, p)  # a body
    assert not side_cut_ppm([_ppm((8, 180, 170, 40), 2.0, 0.25, 0.1)], domain, p)  # lying
    assert not side_cut_ppm([_ppm((8, 180, 30, 80), 6.0, 0.06, 0.1)], domain, p)  # past clamp


def test_a_walkers_slice_as_thick_as_a_stride_drops_tabletops_veto() -> None:
    """A slice half a body wide across the line of sight and a stride thick along it (legs
    apart) is a body's slice with side_ppm_stride; without it only a chest's depth is."""
    domain = FrameDomain(True, 0.5, 640, 480, 5.0, np.array([0.0, 1.0, 0.0]), (8, 0, 640, 480))
    stride = [_ppm((8, 100, 40, 270), 2.7, 0.18, 0.5)]
    assert side_cut_ppm(stride, domain, FusionParams())
    assert not side_cut_ppm(stride, domain, FusionParams(side_ppm_stride=False))
    assert not side_cut_ppm([_ppm((8, 100, 40, 270), 2.7, 0.45, 0.5)], domain, FusionParams())


def test_a_body_cut_by_the_side_on_one_leg_is_no_pole() -> None:
    """Groups seed 216's second frame: the leftmost walker, 3.2 m away, cut by the image side
    (under a third in view: an arm, the side of the torso and one leg), stands on a stem
    narrower than a pole's in ppm's blob; the side cut that leg, so with side_cut_stems it is
    not a pole."""
    frame = list(render_frames("groups", 2, 216, 10.0))[1].to_frame()
    k = _least_in_view(frame, 0.3)
    n_with, n_without, people = _found_only_with(frame, k, FusionParams(side_cut_stems=False))
    assert n_with == people and n_without == people - 1


def test_a_slice_beyond_tabletops_near_range_is_a_person() -> None:
    """Groups seed 204's first frame: six people 3.7-4.7 m away; the leftmost, cut by the
    image side to an arm and a leg (under a sixth in view) 3.9 m away, beyond tabletop's near
    range, is found with side_far_slices and not without; no one else is added."""
    frame = next(iter(render_frames("groups", 1, 204, 10.0))).to_frame()
    truth = frame_truth(frame)
    assert truth is not None
    k = _least_in_view(frame, 0.2)
    assert truth.positions[k][2] > FusionParams().tabletop_near_m
    n_with, n_without, people = _found_only_with(frame, k, FusionParams(side_far_slices=False))
    assert n_with == people and n_without == people - 1
