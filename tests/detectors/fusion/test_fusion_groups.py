"""fusion on people who touch or hide each other: a group member cut by the image side, a
person crossing behind another."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from peoplepose.assignment import match
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.outlines import body_limits
from peoplepose.detectors.fusion.shape import Outline
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames
from peoplepose.synth.truth import GROUP, GROUP_SLOT


@pytest.fixture(scope="module")
def five_cut() -> Frame:
    """The first frame of the groups family's seed 27: five people walking abreast 3.1-3.7 m
    away, the leftmost cut by the image side (a fifth of the body in view), and a sixth
    person behind the group."""
    return next(iter(render_frames("groups", 1, 27, 10.0))).to_frame()


def _group_found(frame: Frame, params: FusionParams) -> tuple[list[int], int]:
    """The group slots fusion finds (gate 0.5 m) and its detections nearer the midpoint of
    two unfound neighbours than either (two reported as one)."""
    truth = frame_truth(frame)
    assert truth is not None and frame.ground_truth is not None
    found = FusionDetector(params).detect(frame).positions().reshape(-1, 3)
    paired = {int(t) for t, _ in match(truth.positions, found, 0.5).pairs}
    slots = {
        int(p.attributes[GROUP_SLOT]): k
        for k, p in enumerate(frame.ground_truth.poses)
        if GROUP in p.attributes
    }
    merged = 0
    for slot, k in slots.items():
        j = slots.get(slot + 1)
        if j is None or (k in paired and j in paired) or not len(found):
            continue
        middle = (truth.positions[k] + truth.positions[j]) / 2
        gaps = np.linalg.norm(found - middle, axis=1)
        to_k = np.linalg.norm(found - truth.positions[k], axis=1)
        to_j = np.linalg.norm(found - truth.positions[j], axis=1)
        merged += int(((gaps < to_k) & (gaps < to_j) & (np.minimum(to_k, to_j) <= 0.5)).any())
    return sorted(s for s, k in slots.items() if k in paired), merged


def test_the_group_member_cut_by_the_image_side_is_found(five_cut: Frame) -> None:
    assert five_cut.ground_truth is not None
    cut = [p for p in five_cut.ground_truth.poses if p.attributes.get(GROUP_SLOT) == "4"]
    assert len(cut) == 1 and float(cut[0].attributes["visible_fraction"]) < 0.3
    found, merged = _group_found(five_cut, FusionParams())
    assert found == [0, 1, 2, 3, 4]
    assert merged == 0


def test_without_the_head_at_the_side_tabletops_silence_drops_the_cut_member(
    five_cut: Frame,
) -> None:
    found, _ = _group_found(five_cut, FusionParams(side_cut_heads=False, side_ppm=False))
    assert found == [0, 1, 2, 3]  # ppm alone sees it; tabletop's silence counts against it
    # ppm's cluster there is a slice at the side (side_ppm): tabletop's silence does not count
    found, _ = _group_found(five_cut, FusionParams(side_cut_heads=False))
    assert found == [0, 1, 2, 3, 4]


@pytest.fixture(scope="module")
def crossing() -> Frame:
    """The first frame of the hall family's seed 2: a person 2.9 m away crossing behind one
    at 2.0 m, half of the body in view, shoulders hidden by the nearer person."""
    return next(iter(render_frames("hall", 1, 2, 10.0))).to_frame()


def _found_near(frame: Frame, params: FusionParams, spot: tuple[float, float, float]) -> bool:
    found = FusionDetector(params).detect(frame).positions().reshape(-1, 3)
    return bool(len(found)) and float(np.linalg.norm(found - spot, axis=1).min()) <= 0.5


def test_a_person_behind_another_is_found_by_the_head_above_hidden_shoulders(
    crossing: Frame,
) -> None:
    truth = frame_truth(crossing)
    assert truth is not None and crossing.ground_truth is not None
    behind = next(
        tuple(truth.positions[k])
        for k, p in enumerate(crossing.ground_truth.poses)
        if abs(float(truth.positions[k][2]) - 2.85) < 0.1
    )
    assert _found_near(crossing, FusionParams(), behind)
    assert not _found_near(crossing, FusionParams(hidden_shoulders=False), behind)


def test_hidden_shoulders_let_a_head_wide_top_pass_without_their_width() -> None:
    limits = body_limits(FusionParams())
    narrow = Outline(top_m=1.7, head_m=0.15, shoulders_m=0.08, points=2000)
    assert not limits.person(narrow)  # a pole with a knob: no shoulders below the head
    assert limits.person(replace(narrow, hidden=True))
    assert not limits.person(replace(narrow, head_m=0.05, hidden=True))  # a pole's top
    assert not body_limits(FusionParams(hidden_shoulders=False)).person(
        replace(narrow, hidden=True)
    )
