"""Per-frame counts (TP, FP, FN, TN) and their totals with the paper's ratios; people counts."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from peoplepose.assignment import DEFAULT_GATE_M, Match, match


@dataclass(frozen=True)
class FrameScore:
    """One detector on one frame: the counts and the distances (m) of its gated pairs."""

    tp: int
    fp: int
    fn: int
    tn: int
    errors: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))

    @property
    def error_sum(self) -> float:
        """Sum of the pair distances, metres."""
        return float(self.errors.sum())

    @classmethod
    def of_match(cls, result: Match) -> FrameScore:
        """The counts of a gated match: pairs TP, unpaired people FN, unpaired detections FP,
        and one TN when the frame has neither people nor detections."""
        tp = len(result.pairs)
        fp = len(result.unmatched_det)
        fn = len(result.unmatched_truth)
        return cls(tp, fp, fn, int(tp + fp + fn == 0), result.distances)


def score_frame(
    truth: npt.ArrayLike, detections: npt.ArrayLike, gate_m: float = DEFAULT_GATE_M
) -> FrameScore:
    """Score one frame: paired = TP, unpaired people = FN, unpaired detections = FP, empty = TN."""
    return FrameScore.of_match(match(truth, detections, gate_m))


def _ratio(numerator: float, denominator: float) -> float | None:
    return None if denominator == 0 else numerator / denominator


@dataclass
class Totals:
    """Counts summed over frames; the ratios are None when their denominator is zero.

    ``frames`` counts the scored frames, ``frames_run`` the frames the detector ran on (the
    basis of ``fps``), ``runtime_ms`` its time on them.
    """

    tp: int = 0
    tn: int = 0
    fp: int = 0
    fn: int = 0
    frames: int = 0
    error_sum: float = 0.0
    frames_run: int = 0
    runtime_ms: float = 0.0

    def add(self, score: FrameScore | None, runtime_ms: float = 0.0) -> None:
        """Add one frame the detector ran on (``score`` None when the frame had no truth)."""
        self.frames_run += 1
        self.runtime_ms += runtime_ms
        if score is not None:
            self.tp += score.tp
            self.tn += score.tn
            self.fp += score.fp
            self.fn += score.fn
            self.frames += 1
            self.error_sum += score.error_sum

    def merge(self, other: Totals) -> None:
        """Add another set of totals to these."""
        self.tp += other.tp
        self.tn += other.tn
        self.fp += other.fp
        self.fn += other.fn
        self.frames += other.frames
        self.error_sum += other.error_sum
        self.frames_run += other.frames_run
        self.runtime_ms += other.runtime_ms

    @property
    def pairs(self) -> int:
        """Number of gated pairs (the true positives)."""
        return self.tp

    @property
    def accuracy(self) -> float | None:
        """(TP + TN) / (TP + TN + FP + FN)."""
        return _ratio(self.tp + self.tn, self.tp + self.tn + self.fp + self.fn)

    @property
    def hit_rate(self) -> float | None:
        """TP / (TP + FN), as the paper names it."""
        return _ratio(self.tp, self.tp + self.fn)

    @property
    def precision(self) -> float | None:
        """TP / (TP + FP)."""
        return _ratio(self.tp, self.tp + self.fp)

    @property
    def recall(self) -> float | None:
        """TP / (TP + FN), the same as the hit rate."""
        return self.hit_rate

    @property
    def f1(self) -> float | None:
        """2 TP / (2 TP + FP + FN)."""
        return _ratio(2 * self.tp, 2 * self.tp + self.fp + self.fn)

    @property
    def mean_error_m(self) -> float | None:
        """Mean 3-D distance of the pairs, metres."""
        return _ratio(self.error_sum, self.tp)

    @property
    def fps(self) -> float | None:
        """Frames per second of detector time."""
        return _ratio(self.frames_run, self.runtime_ms / 1000.0)


@dataclass
class PeopleStats:
    """One method's detections over some frames: how many, how sure, how many confirmed, and
    (from the frames table) on how many frames it saw anyone and the most it saw on one."""

    people: int = 0
    confidence_sum: float = 0.0
    confirmed: int = 0
    frames_with_people: int = 0
    people_max: int | None = None

    def merge(self, other: PeopleStats) -> None:
        """Add another set of stats to these."""
        self.people += other.people
        self.confidence_sum += other.confidence_sum
        self.confirmed += other.confirmed
        self.frames_with_people += other.frames_with_people
        if other.people_max is not None:
            self.people_max = max(self.people_max or 0, other.people_max)
