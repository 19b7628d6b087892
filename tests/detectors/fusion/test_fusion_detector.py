"""The fusion detector on real uc3m frames, and its tracks over a still sequence."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from shared_data import shared_data_dir

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.fusion.depth import share_depth_work, subsampled
from peoplepose.detectors.fusion.tracking import Tracker, TrackerConfig
from peoplepose.errors import ParameterError
from peoplepose.frame import Frame
from peoplepose.io.importers.uc3m import read_frame, to_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames


def _frame(name: str, index: int = 0) -> Frame:
    frame = to_frame(read_frame(shared_data_dir() / "uc3m" / "depth", name), index=index)
    return replace(frame, stamp_ns=index * 100_000_000, cache={})


def test_fusion_finds_alberto_with_sources_and_spread() -> None:
    frame = _frame("alberto1")
    truth = frame_truth(frame)
    assert truth is not None
    out = FusionDetector().detect(frame)
    assert len(out.poses) == 1
    person = out.poses[0]
    assert np.linalg.norm(np.asarray(person.position) - truth.positions[0]) < 0.3
    sources = person.attributes["sources"].split(",")
    assert {"tabletop", "ppm"} <= set(sources)
    assert person.std_dev > 0
    assert person.attributes["track_id"] == "1"
    assert person.user is not None and person.mask_pixels > 1000


def test_a_still_person_keeps_one_track_and_is_bridged_over_a_dropout() -> None:
    fusion = FusionDetector(FusionParams(sources="tabletop,ppm"))
    ids = []
    for index in range(4):
        out = fusion.detect(_frame("alberto1", index))
        ids.append([p.attributes["track_id"] for p in out.poses])
    assert ids == [["1"]] * 4
    dropped = _frame("alberto1", 4)
    assert dropped.labels is not None and dropped.depth is not None
    depth = dropped.depth.copy()
    depth[dropped.labels > 0] = np.nan  # the sensor loses the person for one frame
    dropped = replace(dropped, depth=depth, cache={})
    assert FusionDetector(FusionParams(sources="tabletop,ppm")).detect(dropped).poses == []
    bridged = fusion.detect(dropped)
    assert [p.attributes["track_id"] for p in bridged.poses] == ["1"]
    assert bridged.poses[0].attributes["sources"] == "track"


def test_a_track_ends_when_the_depth_shows_it_is_gone() -> None:
    fusion = FusionDetector(FusionParams(sources="tabletop,ppm"))
    for index in range(4):
        fusion.detect(_frame("alberto1", index))
    empty = fusion.detect(_frame("empty_lab", 4))
    assert all(p.attributes["sources"] != "track" for p in empty.poses)
    fusion.reset()
    assert fusion.tracker.tracks == []


def test_tracker_keeps_ids_of_two_walkers() -> None:
    tracker = Tracker(TrackerConfig(gate_m=0.6, confirm_hits=3, timeout_s=1.0))
    seen: list[list[int]] = []
    for step in range(10):
        tracker.predict(0.1)
        positions = np.array([[-1.0 + 0.1 * step, 0.0, 3.0], [1.0, 0.0, 2.0 + 0.05 * step]])
        assigned = tracker.associate(positions)
        tracks = tracker.update(positions, np.full(2, 0.05), assigned)
        tracker.prune()
        seen.append([t.track_id for t in tracks])
    assert seen == [[1, 2]] * 10
    assert all(t.confirmed for t in tracker.tracks)


def test_unknown_source_is_a_parameter_error() -> None:
    with pytest.raises(ParameterError, match="unknown detector"):
        FusionParams(sources="tabletop,lidar")


def test_fusion_finds_both_people_of_david_arnaud1() -> None:
    fusion = FusionDetector()
    frame = _frame("david_arnaud1")
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 2
    found = np.array(fusion.detect(frame).positions())
    assert found.shape == (2, 3)
    gaps = np.linalg.norm(truth.positions[:, None, :] - found[None, :, :], axis=2)
    assert gaps.min(axis=1).max() < 0.5


@pytest.mark.xfail(strict=True, reason="a 1.26 m humanoid robot is seen by tabletop and ppm")
def test_fusion_finds_nobody_in_the_empty_lab() -> None:
    assert FusionDetector().detect(_frame("empty_lab")).poses == []


def test_tracks_keep_their_ids_over_a_synthetic_sequence() -> None:
    fusion = FusionDetector()
    ids_by_truth: dict[int, set[str]] = {}
    for synth in render_frames("low_robot", 8, 0, fps=10.0):
        frame = synth.to_frame()
        out = fusion.detect(frame)
        truth = frame_truth(frame)
        assert truth is not None
        for pose in out.poses:
            gaps = np.linalg.norm(truth.positions - np.asarray(pose.position), axis=1)
            if len(gaps) and gaps.min() < 0.5:
                ids_by_truth.setdefault(int(truth.ids[gaps.argmin()]), set()).add(
                    pose.attributes["track_id"]
                )
    assert len(ids_by_truth) >= 2
    assert all(len(ids) == 1 for ids in ids_by_truth.values())


def test_a_leaning_persons_head_cluster_is_not_a_second_person() -> None:
    frame = _frame("david_arnaud3")  # the left one leans forward: ppm splits him in two
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 2
    found = np.array(FusionDetector().detect(frame).positions())
    assert found.shape == (2, 3)
    gaps = np.linalg.norm(truth.positions[:, None, :] - found[None, :, :], axis=2)
    assert gaps.min(axis=1).max() < 0.5


def test_the_half_res_pass_keeps_one_pixel_depth_edges_as_barriers() -> None:
    frame = _frame("alberto1")
    plane = geo.ground_plane(frame)
    small = subsampled(frame, 2)
    share_depth_work(frame, small, 2, (30.0, 90.0))
    full = geo.depth_canny(frame) == 0
    half = geo.depth_canny(small) == 0  # the cached, pooled full-res edges
    assert half.shape == (240, 320)
    blocks = full.reshape(240, 2, 320, 2).any(axis=(1, 3))
    assert np.array_equal(half, blocks)  # a small pixel is an edge if any of its block is
    assert full.sum() > 1000  # and the person's outline is an edge at all
    assert plane is not None and geo.ground_plane(small) is plane


def test_whole_frame_scans_hog_every_nth_frame_and_face_half_a_period_later() -> None:
    fusion = FusionDetector(FusionParams(full_frame_every_n=4, full_hog=True, full_face=True))
    hog, face = [], []
    for index in range(9):
        fusion._frames = index
        hog.append(fusion._full_frame("hog"))
        face.append(fusion._full_frame("face"))
    assert [i for i, on in enumerate(hog) if on] == [0, 4, 8]
    assert [i for i, on in enumerate(face) if on] == [0, 2, 6]


def test_whole_frame_scans_switched_off_leave_hog_and_face_to_the_proposals_regions() -> None:
    fusion = FusionDetector(FusionParams(full_frame_every_n=4, full_face=True))
    frames = range(9)
    hog, face = [], []
    for index in frames:
        fusion._frames = index
        hog.append(fusion._full_frame("hog"))
        face.append(fusion._full_frame("face"))
    assert not any(hog)  # not even the first frame after reset()
    assert [i for i, on in enumerate(face) if on] == [0, 2, 6]
    fusion = FusionDetector(FusionParams(full_hog=True))
    fusion._frames = 0
    assert fusion._full_frame("hog") and not fusion._full_frame("face")
