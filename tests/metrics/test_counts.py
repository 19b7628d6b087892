"""Hand-made scoring cases: gating, assignment, counts and the ratios."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from peoplepose.assignment import match
from peoplepose.frame import CameraModel, Frame
from peoplepose.io.importers.uc3m import read_frame, to_frame
from peoplepose.metrics.counts import Totals, score_frame
from peoplepose.metrics.truth import frame_truth, truth_from_labels
from peoplepose.people import PeoplePose, PeoplePoseList

PERSON = np.array([[0.0, 0.0, 2.0]])
NEAR = np.array([[0.4, 0.0, 2.0]])


def test_detection_04m_away_is_tp_at_gate_05() -> None:
    score = score_frame(PERSON, NEAR, gate_m=0.5)
    assert (score.tp, score.fp, score.fn, score.tn) == (1, 0, 0, 0)
    assert score.error_sum == pytest.approx(0.4)


def test_detection_04m_away_is_fp_and_fn_at_gate_03() -> None:
    score = score_frame(PERSON, NEAR, gate_m=0.3)
    assert (score.tp, score.fp, score.fn, score.tn) == (0, 1, 1, 0)
    assert score.errors.size == 0


def test_two_people_one_detection_pairs_the_nearer() -> None:
    truth = np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 3.0]])
    result = match(truth, np.array([[0.9, 0.1, 3.1]]), gate_m=0.5)
    assert result.pairs.tolist() == [[1, 0]]
    assert result.unmatched_truth.tolist() == [0]
    assert result.unmatched_det.tolist() == []
    score = score_frame(truth, np.array([[0.9, 0.1, 3.1]]))
    assert (score.tp, score.fp, score.fn, score.tn) == (1, 0, 1, 0)


def test_no_people_and_no_detections_is_one_tn() -> None:
    score = score_frame(np.zeros((0, 3)), np.zeros((0, 3)))
    assert (score.tp, score.fp, score.fn, score.tn) == (0, 0, 0, 1)


def test_people_without_detections_are_fn() -> None:
    truth = np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 3.0]])
    result = match(truth, np.zeros((0, 3)))
    assert result.pairs.shape == (0, 2) and result.unmatched_truth.tolist() == [0, 1]
    assert result.unmatched_det.tolist() == [] and result.distances.size == 0
    score = score_frame(truth, np.zeros((0, 3)))
    assert (score.tp, score.fp, score.fn, score.tn) == (0, 0, 2, 0)


def test_detection_without_people_is_fp_not_tn() -> None:
    score = score_frame(np.zeros((0, 3)), NEAR)
    assert (score.tp, score.fp, score.fn, score.tn) == (0, 1, 0, 0)


def test_gate_inf_pairs_everything_like_the_original_benchmark() -> None:
    far = np.array([[5.0, 0.0, 9.0]])
    score = score_frame(PERSON, far, gate_m=math.inf)
    assert (score.tp, score.fp, score.fn) == (1, 0, 0)
    assert score.error_sum == pytest.approx(math.hypot(5.0, 7.0))
    assert score_frame(PERSON, far, gate_m=0.5).tp == 0


def test_gated_assignment_prefers_more_pairs_within_the_gate() -> None:
    # Minimum total distance pairs (t0,d0)+(t1,d1) = 0.1 + 0.9; only (t0,d1)+(t1,d0) fit the gate.
    truth = np.array([[0.0, 0, 2], [0.5, 0, 2]])
    dets = np.array([[0.1, 0, 2], [-0.4, 0, 2]])
    assert len(match(truth, dets, gate_m=math.inf).pairs) == 2
    gated = match(truth, dets, gate_m=0.45)
    assert sorted(map(tuple, gated.pairs.tolist())) == [(0, 1), (1, 0)]


def _max_gated_pairs(distance: np.ndarray, gate: float) -> int:
    n, m = distance.shape
    best = 0
    for perm in itertools.permutations(range(m), min(n, m)):
        best = max(best, sum(distance[i, j] <= gate for i, j in enumerate(perm)))
    return best


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-2, 2)] * 3), max_size=4),
    st.lists(st.tuples(*[st.floats(-2, 2)] * 3), max_size=4),
    st.floats(0.05, 3.0),
)
def test_match_makes_the_most_pairs_within_the_gate(
    truth: list[tuple[float, float, float]], dets: list[tuple[float, float, float]], gate: float
) -> None:
    t = np.array(truth).reshape(-1, 3)
    d = np.array(dets).reshape(-1, 3)
    result = match(t, d, gate_m=gate)
    assert np.all(result.distances <= gate)
    assert len(result.pairs) + len(result.unmatched_truth) == len(t)
    assert len(result.pairs) + len(result.unmatched_det) == len(d)
    if len(t) and len(d):
        distance = np.linalg.norm(t[:, None] - d[None], axis=2)
        if len(t) > len(d):
            distance = distance.T
        assert len(result.pairs) == _max_gated_pairs(distance, gate)


def test_match_rejects_bad_shapes_and_gates() -> None:
    with pytest.raises(ValueError, match=r"shape \(N, 3\), but got shape \(2, 2\)"):
        match(np.zeros((2, 2)), PERSON)
    with pytest.raises(ValueError, match="gate_m must be >= 0"):
        match(PERSON, PERSON, gate_m=-1.0)


def test_non_finite_detection_pairs_with_nothing() -> None:
    score = score_frame(PERSON, np.array([[np.nan, 0.0, 2.0]]), gate_m=math.inf)
    assert (score.tp, score.fp, score.fn) == (0, 1, 1)


def test_totals_formulas() -> None:
    totals = Totals(tp=6, tn=2, fp=2, fn=2, frames=10, error_sum=0.6, frames_run=10)
    totals.runtime_ms = 500.0
    assert totals.accuracy == pytest.approx(8 / 12)
    assert totals.hit_rate == pytest.approx(6 / 8)
    assert totals.recall == totals.hit_rate
    assert totals.precision == pytest.approx(6 / 8)
    assert totals.f1 == pytest.approx(12 / 16)
    assert totals.mean_error_m == pytest.approx(0.1)
    assert totals.fps == pytest.approx(20.0)


def test_totals_with_zero_denominators_are_none() -> None:
    empty = Totals()
    assert [empty.accuracy, empty.hit_rate, empty.precision, empty.f1, empty.mean_error_m] == [
        None
    ] * 5
    assert empty.fps is None
    only_tn = Totals(tn=3, frames=3)
    assert only_tn.accuracy == 1.0
    assert only_tn.hit_rate is None
    assert only_tn.precision is None


def test_totals_add_counts_scored_and_run_frames() -> None:
    totals = Totals()
    totals.add(score_frame(PERSON, NEAR), runtime_ms=10.0)
    totals.add(None, runtime_ms=30.0)
    assert (totals.tp, totals.frames, totals.frames_run) == (1, 1, 2)
    assert totals.fps == pytest.approx(50.0)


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
