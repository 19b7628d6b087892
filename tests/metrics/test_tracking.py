"""CLEAR-MOT and IDF1 on hand-made sequences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from peoplepose.metrics.tracking import clear_mot

A = (0.0, 0.0, 2.0)
B = (1.0, 0.0, 3.0)


def test_perfect_tracks_score_one() -> None:
    frames = [([1, 2], [A, B], [7, 8], [A, B])] * 4
    scores = clear_mot(frames, 0.5)
    assert scores.mota == 1.0
    assert scores.idf1 == 1.0
    assert scores.id_switches == 0
    assert scores.motp_m == 0.0


def test_an_id_switch_is_counted_once_and_lowers_mota() -> None:
    frames = [([1], [A], [7], [A])] * 2 + [([1], [A], [9], [A])] * 2
    scores = clear_mot(frames, 0.5)
    assert scores.id_switches == 1
    assert scores.mota == pytest.approx(1 - 1 / 4)
    # the best one-to-one identity assignment keeps 2 of 4 frames
    assert scores.idf1 == pytest.approx(2 * 2 / (4 + 4))


def test_mota_formula_with_misses_false_positives_and_motp() -> None:
    near = (0.0, 0.0, 2.3)
    frames = [
        ([1], [A], [5], [near]),  # match at 0.3 m
        ([1], [A], [], []),  # miss
        ([], [], [5], [B]),  # false positive
        ([1], [A], [5], [(3.0, 0.0, 2.0)]),  # beyond the gate: one miss and one FP
    ]
    scores = clear_mot(frames, 0.5)
    assert (scores.matches, scores.misses, scores.false_positives) == (1, 2, 2)
    assert scores.truth == 3
    assert scores.mota == pytest.approx(1 - (2 + 2 + 0) / 3)
    assert scores.motp_m == pytest.approx(0.3)


def test_previous_pair_is_kept_while_inside_the_gate() -> None:
    # track 8 is closer in frame 2, but track 7 is still inside the gate: no switch
    frames = [
        ([1], [A], [7], [A]),
        ([1], [A], [7, 8], [(0.0, 0.0, 2.4), A]),
    ]
    scores = clear_mot(frames, 0.5)
    assert scores.id_switches == 0
    assert scores.false_positives == 1


def test_crossing_tracks_swap_ids() -> None:
    frames = [([1, 2], [A, B], [7, 8], [A, B]), ([1, 2], [A, B], [7, 8], [B, A])]
    scores = clear_mot(frames, 0.5)
    assert scores.id_switches == 2


def test_no_truth_leaves_mota_undefined_and_infinite_gate_pairs_everything() -> None:
    assert clear_mot([([], [], [3], [A])], 0.5).mota is None
    far = clear_mot([([1], [A], [3], [(50.0, 0.0, 2.0)])], math.inf)
    assert far.matches == 1


def test_bad_input_is_rejected() -> None:
    with pytest.raises(ValueError, match="unique"):
        clear_mot([([1, 1], [A, A], [], [])], 0.5)
    with pytest.raises(ValueError, match="one"):
        clear_mot([([1], np.zeros((2, 3)), [], [])], 0.5)
    with pytest.raises(ValueError, match="gate_m"):
        clear_mot([], -1.0)
