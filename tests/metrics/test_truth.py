"""A frame's truth: people from a user mask (real and hand-made), or the recording's own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from peoplepose.frame import CameraModel, Frame
from peoplepose.io.importers.uc3m import read_frame, to_frame
from peoplepose.metrics.truth import frame_truth, truth_from_labels
from peoplepose.people import PeoplePose, PeoplePoseList


def test_truth_from_labels_on_a_real_uc3m_frame(shared_data: Path) -> None:
    frame = to_frame(read_frame(shared_data / "uc3m" / "depth", "david_arnaud1"))
    assert frame.labels is not None
    positions, ids = truth_from_labels(frame.labels, frame.points())
    assert ids.tolist() == [1, 2]
    assert positions.shape == (2, 3)
    assert np.all((positions[:, 2] > 1.5) & (positions[:, 2] < 6.0))
    assert positions[0, 0] < positions[1, 0]  # person 1 stands left of person 2


def test_truth_from_labels_drops_small_blobs_and_pixels_without_depth() -> None:
    camera = CameraModel.kinect_default(8, 6)
    labels = np.zeros((6, 8), np.uint8)
    labels[:, :4] = 1
    labels[0, 7] = 2
    depth = np.full((6, 8), 2.0, np.float32)
    depth[:, 0] = np.nan
    frame = Frame(None, depth, camera, labels=labels)
    positions, ids = truth_from_labels(labels, frame.points(), min_pixels=5)
    assert ids.tolist() == [1]
    assert positions[0, 2] == pytest.approx(2.0)
    assert frame_truth(frame, min_pixels=30) is not None
    assert len(frame_truth(frame, min_pixels=30).ids) == 0  # type: ignore[union-attr]


def test_frame_truth_prefers_ground_truth_and_is_none_without_either() -> None:
    camera = CameraModel.kinect_default(8, 6)
    depth = np.full((6, 8), 2.0, np.float32)
    labels = np.ones((6, 8), np.uint8)
    gt = PeoplePoseList("ground_truth", [PeoplePose((1.0, 0.0, 3.0), attributes={"id": "7"})])
    truth = frame_truth(Frame(None, depth, camera, labels=labels, ground_truth=gt))
    assert truth is not None
    assert truth.source == "ground_truth"
    assert truth.ids.tolist() == [7]
    assert truth.positions.tolist() == [[1.0, 0.0, 3.0]]
    from_labels = frame_truth(Frame(None, depth, camera, labels=labels))
    assert from_labels is not None
    assert from_labels.source == "labels"
    assert frame_truth(Frame(None, depth, camera)) is None


def test_synthetic_truth_ids_are_the_rendered_person_ids() -> None:
    from peoplepose.synth import synth_frame

    frame = synth_frame("lab", seed=0, index=0, width=160, height=120)  # persons 1 and 3 seen
    truth = frame_truth(frame)
    assert truth is not None and frame.ground_truth is not None
    named = [int(p.attributes["person_id"]) for p in frame.ground_truth.poses]
    assert named == [1, 3] and truth.ids.tolist() == named
