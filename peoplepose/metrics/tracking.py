"""CLEAR-MOT tracking scores (MOTA, MOTP, ID switches) and IDF1 at a 3-D distance gate."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from peoplepose.assignment import DEFAULT_GATE_M, match

TrackFrame = tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]


def _ratio(numerator: float, denominator: float) -> float | None:
    return None if denominator == 0 else numerator / denominator


@dataclass(frozen=True)
class TrackingScores:
    """Counts over a sequence and the scores built from them (None when undefined).

    ``truth`` and ``tracked`` count true people and track detections over all frames;
    ``matches`` the gated pairs, ``distance_sum_m`` their summed 3-D distances; ``idtp``
    the pairs that agree with the one-to-one best identity assignment (IDF1).
    """

    frames: int
    truth: int
    tracked: int
    matches: int
    false_positives: int
    misses: int
    id_switches: int
    distance_sum_m: float
    idtp: int

    @property
    def mota(self) -> float | None:
        """1 - (misses + false positives + ID switches) / true people."""
        errors = self.misses + self.false_positives + self.id_switches
        ratio = _ratio(errors, self.truth)
        return None if ratio is None else 1.0 - ratio

    @property
    def motp_m(self) -> float | None:
        """Mean 3-D distance of the matched pairs, metres (lower is better)."""
        return _ratio(self.distance_sum_m, self.matches)

    @property
    def idf1(self) -> float | None:
        """2 IDTP / (true people + track detections)."""
        return _ratio(2 * self.idtp, self.truth + self.tracked)


def _ids(array: npt.ArrayLike, name: str) -> npt.NDArray[np.int64]:
    ids = np.asarray(array, dtype=np.int64).reshape(-1)
    if len(np.unique(ids)) != len(ids):
        msg = f"{name} must be unique within a frame, but got {ids.tolist()}"
        raise ValueError(msg)
    return ids


def _positions(array: npt.ArrayLike, count: int, name: str) -> npt.NDArray[np.float64]:
    pos = np.asarray(array, dtype=np.float64).reshape(-1, 3) if count else np.zeros((0, 3))
    if len(pos) != count:
        msg = f"{name} must have one (x, y, z) row per id ({count}), but got shape {pos.shape}"
        raise ValueError(msg)
    return pos


def _frame_pairs(
    t_ids: npt.NDArray[np.int64],
    t_pos: npt.NDArray[np.float64],
    k_ids: npt.NDArray[np.int64],
    k_pos: npt.NDArray[np.float64],
    previous: dict[int, int],
    gate_m: float,
) -> list[tuple[int, int, float]]:
    """Pairs (truth row, track row, distance): last frame's pairs kept while within the gate,
    the rest by gated Hungarian assignment (CLEAR-MOT)."""
    distance = np.linalg.norm(t_pos[:, None, :] - k_pos[None, :, :], axis=2)
    track_row = {int(k): j for j, k in enumerate(k_ids)}
    pairs: list[tuple[int, int, float]] = []
    for i, tid in enumerate(t_ids):
        prev = previous.get(int(tid))
        j = None if prev is None else track_row.get(prev)
        if j is not None and math.isfinite(distance[i, j]) and distance[i, j] <= gate_m:
            pairs.append((i, j, float(distance[i, j])))
    used_t = {i for i, _, _ in pairs}
    used_k = {j for _, j, _ in pairs}
    rest_t = np.array([i for i in range(len(t_ids)) if i not in used_t], np.int64)
    rest_k = np.array([j for j in range(len(k_ids)) if j not in used_k], np.int64)
    if len(rest_t) and len(rest_k):
        extra = match(t_pos[rest_t], k_pos[rest_k], gate_m)
        for (a, b), dist in zip(extra.pairs, extra.distances, strict=True):
            pairs.append((int(rest_t[a]), int(rest_k[b]), float(dist)))
    return pairs


def _idtp(co_matched: Counter[tuple[int, int]]) -> int:
    """The most pairs a one-to-one assignment of truth ids to track ids can keep."""
    if not co_matched:
        return 0
    truth_ids = sorted({t for t, _ in co_matched})
    track_ids = sorted({k for _, k in co_matched})
    gain = np.zeros((len(truth_ids), len(track_ids)))
    t_row = {t: i for i, t in enumerate(truth_ids)}
    k_col = {k: j for j, k in enumerate(track_ids)}
    for (t, k), n in co_matched.items():
        gain[t_row[t], k_col[k]] = n
    rows, cols = linear_sum_assignment(gain, maximize=True)
    return int(gain[rows, cols].sum())


def clear_mot(frames: Iterable[TrackFrame], gate_m: float = DEFAULT_GATE_M) -> TrackingScores:
    """CLEAR-MOT and IDF1 over a sequence of (truth_ids, truth_pos, track_ids, track_pos).

    Per frame, a true person stays paired with last frame's track while it is within the gate;
    the others are paired by gated Hungarian assignment. An ID switch is a true person paired
    with a track other than the one it was last paired with. IDF1 pairs truth ids with track
    ids one-to-one over the whole sequence, counting frames where the two are within the gate.
    """
    if math.isnan(gate_m) or gate_m < 0:
        msg = f"gate_m must be >= 0 (or inf), but got {gate_m}"
        raise ValueError(msg)
    n_frames = truth = tracked = matches = fps = misses = switches = 0
    distance_sum = 0.0
    last: dict[int, int] = {}
    co_matched: Counter[tuple[int, int]] = Counter()
    for truth_ids, truth_pos, track_ids, track_pos in frames:
        t_ids, k_ids = _ids(truth_ids, "truth ids"), _ids(track_ids, "track ids")
        t_pos = _positions(truth_pos, len(t_ids), "truth positions")
        k_pos = _positions(track_pos, len(k_ids), "track positions")
        pairs = _frame_pairs(t_ids, t_pos, k_ids, k_pos, last, gate_m)
        for i, j, dist in pairs:
            tid, kid = int(t_ids[i]), int(k_ids[j])
            if tid in last and last[tid] != kid:
                switches += 1
            last[tid] = kid
            distance_sum += dist
        gated = np.linalg.norm(t_pos[:, None, :] - k_pos[None, :, :], axis=2) <= gate_m
        for i, j in zip(*np.nonzero(gated), strict=True):
            co_matched[int(t_ids[i]), int(k_ids[j])] += 1
        n_frames += 1
        truth += len(t_ids)
        tracked += len(k_ids)
        matches += len(pairs)
        fps += len(k_ids) - len(pairs)
        misses += len(t_ids) - len(pairs)
    return TrackingScores(
        n_frames, truth, tracked, matches, fps, misses, switches, distance_sum, _idtp(co_matched)
    )
