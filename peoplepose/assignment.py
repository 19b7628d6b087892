"""Gated Hungarian assignment of 3-D points to 3-D points (scoring, fusion groups, tracking)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
DEFAULT_GATE_M = 0.5
"""The scoring gate's default (``--gate-m``), metres: pairs farther apart do not count."""


@dataclass(frozen=True)
class Match:
    """Pairs (K, 2) of (truth index, detection index), their distances (K,), and the rest."""

    pairs: IntArray
    distances: FloatArray
    unmatched_truth: IntArray
    unmatched_det: IntArray


def _points(array: npt.ArrayLike, name: str) -> FloatArray:
    points = np.asarray(array, dtype=np.float64)
    if points.size == 0:
        return points.reshape(0, 3)
    if points.ndim != 2 or points.shape[1] != 3:
        msg = f"{name} must have shape (N, 3), but got shape {points.shape}"
        raise ValueError(msg)
    return points


def match(truth: npt.ArrayLike, detections: npt.ArrayLike, gate_m: float = DEFAULT_GATE_M) -> Match:
    """Pair detections with people, minimising 3-D distance; pairs beyond ``gate_m`` do not count.

    Pairs beyond the gate cost more than any set of pairs within it, so the assignment first
    makes as many gated pairs as possible and then the closest ones; ``gate_m = inf`` is the
    original benchmark's ungated assignment. A non-finite position pairs with nothing.
    """
    if math.isnan(gate_m) or gate_m < 0:
        msg = f"gate_m must be >= 0 (or inf), but got {gate_m}"
        raise ValueError(msg)
    t, d = _points(truth, "truth"), _points(detections, "detections")
    if not len(t) or not len(d):
        return Match(
            pairs=np.zeros((0, 2), np.int64),
            distances=np.zeros(0, np.float64),
            unmatched_truth=np.arange(len(t), dtype=np.int64),
            unmatched_det=np.arange(len(d), dtype=np.int64),
        )
    # imported here: scipy is slow to load, and the CLI imports this module for DEFAULT_GATE_M
    from scipy.optimize import linear_sum_assignment

    distance = np.linalg.norm(t[:, None, :] - d[None, :, :], axis=2)
    finite = np.isfinite(distance)
    inside = finite & (distance <= gate_m)
    reach = gate_m if math.isfinite(gate_m) else float(distance[finite].max(initial=0.0))
    cost = np.where(inside, distance, min(len(t), len(d)) * reach + 1.0)
    rows, cols = linear_sum_assignment(cost)
    keep = inside[rows, cols]
    rows, cols = rows[keep], cols[keep]
    return Match(
        pairs=np.stack([rows, cols], axis=1).astype(np.int64).reshape(-1, 2),
        distances=distance[rows, cols].astype(np.float64),
        unmatched_truth=_rest(len(t), rows),
        unmatched_det=_rest(len(d), cols),
    )


def _rest(count: int, used: npt.NDArray[np.intp]) -> IntArray:
    """The indices below ``count`` not in ``used``, ascending (``np.setdiff1d`` of a range)."""
    free = np.ones(count, np.bool_)
    free[used] = False
    return np.flatnonzero(free).astype(np.int64)
