"""fusion's slices at the sides of the view: a person whose head and torso are beyond the image
side, only an arm and a leg in view."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from peoplepose.assignment import match
from peoplepose.detectors.floor import FloorTracker
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.groups import Hit, group_hits
from peoplepose.detectors.fusion.sides import SliceLimits, side_slices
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
