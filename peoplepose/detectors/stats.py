"""Percentiles and extents of point sets, the values numpy gives, without its per-call cost.

``np.percentile`` spends about 0.1 ms a call on checks and axis shuffling before it partitions,
and numpy's reductions along axis 0 of a tall (N, 3) array walk it row by row (tens of times
slower than one column at a time); the detectors call both dozens of times a frame on a few
thousand points. These functions compute the same numbers, bit for bit, on float64 input:
``percentiles`` follows numpy's ``linear`` method step by step (the same partition, indexes
and interpolation), ``median`` numpy's median, the column functions take each column on its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]


def percentiles(values: npt.ArrayLike, qs: Sequence[float]) -> F64:
    """``np.percentile(values, qs)`` of 1-D float64 values (linear method), shape (len(qs),)."""
    return _row_percentiles(np.array(values, np.float64, ndmin=2), qs)[:, 0]


def percentile(values: npt.ArrayLike, q: float) -> float:
    """``float(np.percentile(values, q))`` of 1-D float64 values (linear method)."""
    return float(percentiles(values, (q,))[0])


def median(values: npt.ArrayLike) -> float:
    """``float(np.median(values))`` of non-empty 1-D float64 values: numpy's partition at the
    middle index (or the two middle ones, averaged as its mean does), NaN when one is NaN."""
    part = np.array(values, np.float64)
    half = len(part) // 2
    if len(part) % 2:
        part.partition(half)
        middle = float(part[half])
    else:
        part.partition((half - 1, half))
        middle = (float(part[half - 1]) + float(part[half])) / 2
    return float("nan") if _holds_nan(part) else middle


def _holds_nan(values: F64) -> bool:
    """Whether 1-D ``values`` hold a NaN: their maximum is NaN then (numpy's max propagates
    it), and only then; one pass, where numpy's median partitions at the last index for it."""
    return math.isnan(values.max())


def column_percentiles(points: npt.ArrayLike, qs: Sequence[float]) -> F64:
    """``np.percentile(points, qs, axis=0)`` of (N, k) float64 points, shape (len(qs), k)."""
    return _row_percentiles(np.array(np.asarray(points).T, np.float64, order="C"), qs)


def _row_percentiles(rows: F64, qs: Sequence[float]) -> F64:
    """The percentiles ``qs`` of each row of ``rows`` (k, N; partitioned in place), shape
    (len(qs), k), by numpy's steps: the index ``(N - 1) q / 100`` (the last value at or past
    the end), a partition at the neighbouring indexes and -1 (numpy's also at 0, which no
    index here needs: a partition puts each asked index's order statistic there whatever the
    others), numpy's two-sided interpolation, NaN for a row holding one (NaN sorts last)."""
    count = rows.shape[1]
    at = []
    for q in qs:  # Python floats: the same IEEE double arithmetic as numpy's float64
        virtual = (count - 1) * (q / 100)
        low = -1 if virtual >= count - 1 else math.floor(virtual)
        high = -1 if low == -1 else low + 1
        at.append((low, high, virtual - low))
    rows.partition(sorted({-1, *(a for a, _, _ in at), *(b for _, b, _ in at)}), axis=1)
    out = np.empty((len(at), len(rows)))
    for i, (low, high, t) in enumerate(at):
        a, b = rows[:, low], rows[:, high]
        diff = b - a
        out[i] = b - diff * (1 - t) if t >= 0.5 else a + diff * t
    out[:, np.isnan(rows[:, -1])] = np.nan
    return out


def column_extents(points: npt.ArrayLike) -> F64:
    """``np.ptp(points, axis=0)`` of (N, k) points: each column's max minus its min."""
    pts = np.asarray(points)
    return np.array([pts[:, j].max() - pts[:, j].min() for j in range(pts.shape[1])])


def column_minima(points: npt.ArrayLike) -> F64:
    """``points.min(axis=0)`` of (N, k) points."""
    pts = np.asarray(points)
    return np.array([pts[:, j].min() for j in range(pts.shape[1])], pts.dtype)


def column_counts(flags: npt.NDArray[np.bool_]) -> npt.NDArray[np.intp]:
    """``np.count_nonzero(flags, axis=0)`` (``flags.sum(axis=0)``) of a 2-D boolean array: its
    rows added as bytes (under 256 rows: a point's neighbours) or 16-bit counts (under 2**16:
    RANSAC's scored points), where numpy casts every flag to int64 first (several times slower
    on short, wide arrays); numpy's way for more rows."""
    rows = flags.shape[0]
    if rows >= 2**16:
        wide: npt.NDArray[np.intp] = np.count_nonzero(flags, axis=0)
        return wide
    narrow = np.uint8 if rows < 2**8 else np.uint16
    counts = np.add.reduce(flags.view(np.uint8), axis=0, dtype=narrow)
    out: npt.NDArray[np.intp] = counts.astype(np.intp)
    return out


def finite_rows(points: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """``np.isfinite(points).all(axis=1)`` of (N, k) points."""
    pts = np.asarray(points)
    finite: npt.NDArray[np.bool_] = np.isfinite(pts[:, 0])
    for j in range(1, pts.shape[1]):
        finite &= np.isfinite(pts[:, j])
    return finite


def row_nanmedians(rows: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """``np.nanmedian(rows, axis=1)`` of a 2-D float32 array of fewer than 600 columns (numpy
    takes its masked median there: the finite values sorted, the two middle ones, or the
    middle one twice, summed and halved in float32), NaN for a row without any, unwarned; a
    zero may come with the other sign."""
    ordered = np.sort(rows, axis=1)  # NaN last
    counts = np.count_nonzero(~np.isnan(rows), axis=1)
    high = counts // 2
    low = np.where(counts % 2 == 1, high, high - 1)
    index = np.arange(len(rows))
    empty = counts == 0
    a = ordered[index, np.where(empty, 0, low)]
    b = ordered[index, np.where(empty, 0, high)]
    out: npt.NDArray[np.float32] = np.true_divide(a + b, np.float32(2.0), dtype=np.float32)
    out[empty] = np.nan
    return out
