"""fusion on synthetic lab frames: a far, short walker the depth proposes and HOG confirms."""

from __future__ import annotations

from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.rgb import hog_in_box, window_shaped
from peoplepose.metrics.counts import Totals, score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames, synth_frame

# lab, seed 12: one 1.31 m walker 4.4 m away, 150 px tall; tabletop misses them, ppm sees them
# and the whole-frame HOG pass (resize 0.5) is too coarse for them
FAR_BOX = (331, 196, 76, 212)  # ppm's box of them on frame 8, grown by the ROI margin
# empty, seed 29: a coat rack 4.4 m away that ppm takes for a person and HOG scores ~1.1
RACK_BOX = (51, 120, 64, 296)


def test_window_shaped_widens_narrow_boxes_about_their_centre_within_the_image() -> None:
    assert window_shaped((100, 50, 40, 200), 640) == (60, 50, 120, 200)
    assert window_shaped((0, 0, 40, 200), 640) == (0, 0, 120, 200)
    assert window_shaped((620, 0, 20, 200), 640) == (520, 0, 120, 200)
    assert window_shaped((100, 0, 300, 200), 640) == (100, 0, 300, 200)


def test_hog_on_a_proposal_confirms_the_far_walker_and_not_the_coat_rack() -> None:
    walker = synth_frame("lab", 12, 8)
    assert hog_in_box(walker, FAR_BOX, 160, 1.05, 1.25) is not None
    rack = synth_frame("empty", 29, 1)
    assert hog_in_box(rack, RACK_BOX, 160, 1.05, 0.0) is not None  # HOG alone is fooled
    assert hog_in_box(rack, RACK_BOX, 160, 1.05, 1.25) is None


def test_fusion_reports_the_far_walker_that_only_ppm_and_hog_see() -> None:
    fusion = FusionDetector()
    totals = Totals()
    for rendered in render_frames("lab", 12, 12, 30.0):
        frame = rendered.to_frame()
        truth = frame_truth(frame)
        assert truth is not None
        totals.add(score_frame(truth.positions, fusion.detect(frame).positions(), 0.5))
    assert totals.fp == 0
    assert totals.tp >= 5  # frames 7-11 (was 0 of 12: tabletop's silence and no HOG check)


def test_a_still_checks_the_proposals_the_whole_frame_hog_pass_missed() -> None:
    frame = synth_frame("lab", 12, 8)  # first frame after reset: whole-frame passes run
    truth = frame_truth(frame)
    assert truth is not None
    # ppm's reliability lowered (default 0.75) so that its far proposal alone is ambiguous;
    # seated_heads off, whose proposal of the same person's top would settle it without hog
    params = FusionParams(rel_ppm=0.6, seated_heads=False, full_hog=True, full_face=True)
    out = FusionDetector(params).detect(frame)
    assert score_frame(truth.positions, out.positions(), 0.5).tp == 1
    assert set(out.poses[0].attributes["sources"].split(",")) == {"ppm", "hog"}
