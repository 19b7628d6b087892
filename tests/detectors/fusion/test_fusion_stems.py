"""fusion's pole check as measured on the home family: a stem's rows judged past the mask's
own row ends (``stem_mask_ends``), unmeasured blobs abstaining (``pole_measured_only``) and a
stem narrow over a length of it (``pole_length_m``)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from family_scenes import render

from peoplepose.detectors import geometry as geo
from peoplepose.detectors import make_detector
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.outlines import body_limits
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.shape import (
    LAYER_M,
    MAX_POINTS,
    Outline,
    mask_row_ends,
    outline,
    stem_width,
)
from peoplepose.detectors.poses import pose_from_mask
from peoplepose.frame import Frame
from peoplepose.synth import render_frames

POLE_M = FusionParams().pole_max_m
LAYERS = round(FusionParams().pole_length_m / LAYER_M)


def _found(frames: list[Frame], params: FusionParams, where: np.ndarray) -> bool:
    """True when fusion, run over ``frames`` in order, reports someone near ``where`` on the
    last one."""
    fusion = FusionDetector(params)
    for frame in frames:
        frame.cache.clear()
        positions = fusion.detect(frame).positions().reshape(-1, 3)
    return len(positions) > 0 and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)


def test_mask_row_ends_are_the_masks_outermost_pixels() -> None:
    frame = render([], 1.3, -10.0)[0]
    mask = np.zeros(frame.shape, np.bool_)
    mask[100, 40:45] = True
    mask[100, 60:70] = True  # two legs: the row ends at the outer edges of both
    mask[101, 50] = True
    pose = pose_from_mask(frame, mask, (0.0, 0.0, 3.0), 1.0)
    left, right = mask_row_ends(pose, np.array([100, 101, 100]))
    assert left.tolist() == [40, 50, 40]
    assert right.tolist() == [69, 50, 69]


def test_stem_width_over_a_length_needs_that_many_narrow_layers() -> None:
    heights = np.repeat(0.15 + LAYER_M * (np.arange(20) + 0.5), 10)
    lateral = np.tile(np.linspace(0.0, 0.2, 10), 20)  # legs: 0.2 m across in every layer
    hand = heights > 0.55  # the top four layers (0.1 m) only a hand's width
    lateral[hand] = np.tile(np.linspace(0.0, 0.03, 10), int(hand.sum()) // 10)
    top = 0.15 + 20 * LAYER_M + 0.8
    assert stem_width(lateral, heights, top) < POLE_M  # one layer in ten is the hand's
    assert not stem_width(lateral, heights, top, 6) < POLE_M  # 0.15 m of it is not
    assert stem_width(lateral, heights, top, 4) < POLE_M  # 0.1 m is


def test_a_pole_with_unmeasured_blobs_abstaining() -> None:
    limits = body_limits(FusionParams())
    pole = Outline(top_m=1.8, head_m=0.1, shoulders_m=0.4, points=2000, stem_m=0.02)
    legs = replace(pole, stem_m=0.12)
    hidden = replace(pole, stem_m=float("nan"))
    assert limits.pole([pole, hidden], POLE_M, measured_only=True)
    assert not limits.pole([pole, hidden], POLE_M)
    assert not limits.pole([pole, legs, hidden], POLE_M, measured_only=True)
    assert not limits.pole([hidden], POLE_M, measured_only=True)
    assert not limits.pole([], POLE_M, measured_only=True)


# home family seed 52, frame 0: a coat stand 2.9 m away that tabletop and ppm both report;
# tabletop's mask, eroded inside the stem's silhouette, never measures a stem, ppm's measures
# one only on rows judged past its mask's row ends
RACK = np.array([-0.55, 0.04, 2.88])


def test_the_stem_of_home_seed_52s_coat_stand_is_measured_past_its_masks_row_ends() -> None:
    frame = next(iter(render_frames("home", 1, 52, 10.0))).to_frame()
    plane = geo.ground_plane(frame)
    assert plane is not None
    found = make_detector("ppm").detect(frame)
    near = np.linalg.norm(found.positions().reshape(-1, 3) - RACK, axis=1)
    pose = found.poses[int(np.argmin(near))]
    assert pose.mask_pixels > MAX_POINTS  # its points are sampled, one in every few pixels
    sampled = outline(pose, frame, plane, stem=True, stem_layers=LAYERS)
    at_ends = outline(pose, frame, plane, stem=True, stem_ends=True, stem_layers=LAYERS)
    assert sampled is not None and at_ends is not None
    assert not sampled.stem_m < POLE_M, sampled  # too few rows judged clear: not measured
    assert at_ends.stem_m < POLE_M, at_ends


def test_the_coat_stand_of_home_seed_52_is_dropped_only_with_both_options() -> None:
    frames = [next(iter(render_frames("home", 1, 52, 10.0))).to_frame()]
    assert not _found(frames, FusionParams(), RACK)
    assert _found(frames, FusionParams(stem_mask_ends=False), RACK)
    assert _found(frames, FusionParams(pole_measured_only=False), RACK)


# hall family seed 4, frame 0: a person walking 2.4 m away whose legs show a few narrow
# layers (a strip at their edge) among layers 0.12-0.2 m wide
WALKER = np.array([-0.28, 0.11, 2.42])


def test_a_person_with_a_few_narrow_layers_is_no_pole() -> None:
    frames = [next(iter(render_frames("hall", 1, 4, 10.0))).to_frame()]
    assert _found(frames, FusionParams(), WALKER)
    assert not _found(frames, FusionParams(pole_length_m=0.0), WALKER)
