"""Fusion's domain rules: tabletop's human-size check on people cut by the depth in view."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.domain import FrameDomain, depth_view, human_blob
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.frame import CameraModel, Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames

P = FusionParams()


def _domain(view: tuple[int, int, int, int] = (8, 0, 640, 480)) -> FrameDomain:
    return FrameDomain(True, 0.3, 640, 480, 5.0, np.array([0.0, 1.0, 0.0]), view)


def _blob(box: tuple[int, int, int, int], width: float, height: float, thick: float) -> PeoplePose:
    x, y, w, h = box
    attributes = {"width_m": f"{width:.2f}", "height_m": f"{height:.2f}"}
    attributes["thickness_m"] = f"{thick:.2f}"
    user = np.ones((h, w), np.uint8)
    return PeoplePose(
        position=(0.0, 0.0, 1.5), user=user, offset_x=x, offset_y=y, attributes=attributes
    )


def test_a_person_seen_side_on_is_human_sized_by_its_floor_depth() -> None:
    assert human_blob(_blob((400, 120, 80, 360), 0.16, 1.53, 0.32), _domain(), P)
    assert not human_blob(_blob((400, 120, 80, 360), 0.16, 1.53, 0.16), _domain(), P)  # a pole


def test_a_close_person_cut_by_the_top_and_bottom_is_kept() -> None:
    cut = _blob((300, 0, 120, 480), 0.4, 0.9, 0.3)  # head above the image, feet below it
    assert human_blob(cut, _domain(), P)
    assert not human_blob(_blob((300, 100, 120, 380), 0.4, 0.9, 0.3), _domain(), P)  # a cupboard


def test_the_blank_band_of_the_depth_cuts_a_body_like_the_image_edge() -> None:
    depth = np.full((480, 640), 2.0, np.float32)
    depth[:, :8] = np.nan  # a Kinect's leftmost columns have no depth
    frame = Frame(rgb=None, depth=depth, camera=CameraModel(525, 525, 319.5, 239.5, 640, 480))
    view = depth_view(frame)
    assert view == (8, 0, 640, 480)
    half = _blob((10, 150, 118, 330), 0.19, 1.39, 0.24)  # the rest of the body is in the band
    assert human_blob(half, _domain(view), P)
    assert not human_blob(half, _domain((0, 0, 640, 480)), P)


def test_fusion_keeps_the_close_people_of_the_partial_preset_at_30_fps() -> None:
    fusion = FusionDetector()
    found = total = 0
    for synth in render_frames("partial", 10, 4):  # the demo's partial recording, 640x480
        frame = synth.to_frame()
        truth = frame_truth(frame)
        assert truth is not None
        out = np.array(fusion.detect(frame).positions()).reshape(-1, 3)
        gaps = np.linalg.norm(truth.positions[:, None, :] - out[None, :, :], axis=2)
        found += int((gaps.min(axis=1) < 0.5).sum()) if len(out) else 0
        total += len(truth.positions)
    assert total == 20
    assert found >= 16  # 4 of 20 with the image-edge rule and no side-on width
