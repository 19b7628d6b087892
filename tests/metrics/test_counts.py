"""Hand-made scoring cases: a frame's counts at a gate, and the totals' ratios."""

from __future__ import annotations

import math

import numpy as np
import pytest

from peoplepose.assignment import match
from peoplepose.metrics.counts import Totals, score_frame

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
