"""Scoring one detector's people on one frame against the frame's truth."""

from __future__ import annotations

from dataclasses import dataclass

from peoplepose.assignment import Match, match
from peoplepose.metrics.counts import FrameScore
from peoplepose.metrics.truth import Truth
from peoplepose.people import PeoplePoseList


@dataclass(frozen=True)
class FrameMatch:
    """One method's people on one frame matched to the truth: the counts and the pairs."""

    score: FrameScore
    match: Match


def score_people(truth: Truth | None, people: PeoplePoseList, gate_m: float) -> FrameMatch | None:
    """The gated match of ``people`` to ``truth``; None when the frame has no truth or the
    method could not run on it (such a frame is neither scored nor a negative)."""
    if truth is None or not people.available:
        return None
    result = match(truth.positions, people.positions(), gate_m)
    return FrameMatch(FrameScore.of_match(result), result)
