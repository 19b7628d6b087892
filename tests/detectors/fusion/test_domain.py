"""Fusion's domain rules: tabletop's human-size check on people cut by the depth in view."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors import make_detector
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.domain import FrameDomain, depth_view, human_blob, silence_weight
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.frame import CameraModel, Frame
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePose
from peoplepose.synth import render_frames, synth_frame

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


def test_tabletop_silence_counts_by_far_weight_beyond_its_near_range() -> None:
    domain = _domain()
    box = (100, 100, 50, 150)
    assert silence_weight("tabletop", box, P.tabletop_near_m - 0.5, domain, P) == 1.0
    assert silence_weight("tabletop", box, P.tabletop_near_m + 1.0, domain, P) == P.far_weight
    assert silence_weight("ppm", box, P.tabletop_near_m + 1.0, domain, P) == 1.0


def test_fusion_reports_far_people_in_an_office_that_only_ppm_cuts_from_the_desks() -> None:
    frame = synth_frame("office", seed=2, index=0)  # camera 0.83 m high, people 4.3-5.7 m away
    truth = frame_truth(frame)
    assert truth is not None
    ppm = make_detector("ppm").detect(frame).positions()
    tabletop = make_detector("tabletop").detect(frame).positions()
    fused = FusionDetector().detect(frame).positions()
    far = [p for p in truth.positions if p[2] > P.tabletop_near_m]
    assert score_frame(np.array(far), tabletop, 0.5).tp == 0
    seen_by_ppm = score_frame(np.array(far), ppm, 0.5).tp
    assert seen_by_ppm >= 2
    assert score_frame(np.array(far), fused, 0.5).tp == seen_by_ppm
