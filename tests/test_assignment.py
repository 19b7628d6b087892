"""Gated Hungarian matching: the most pairs within the gate, shapes and gates checked."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from peoplepose.assignment import match

PERSON = np.array([[0.0, 0.0, 2.0]])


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
