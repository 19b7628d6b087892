"""The detectors' percentiles and column extents equal numpy's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors import stats

# every percentile set the detectors ask for
QS = ((1.0, 99.0), (2.0, 98.0), (99.0,), (1.0,), (2.0,), (0.0, 50.0, 100.0), (12.5, 87.5))


def _samples() -> list[np.ndarray]:
    """Point sets of every size up to 300, then larger ones, with repeats, spikes and signs."""
    rng = np.random.default_rng(7)
    out = []
    for n in [*range(1, 301), 997, 2000, 2999, 3000, 4001, 7999]:
        pts = rng.normal(size=(n, 3)) * rng.uniform(0.01, 3.0, 3) + rng.normal(size=3)
        if n % 3 == 0:
            pts = np.round(pts, 2)  # many ties
        if n % 7 == 0:
            pts[rng.integers(0, n)] *= 1e3  # a flying pixel
        out.append(pts)
    return out


@pytest.mark.parametrize("qs", QS)
def test_percentiles_equal_numpys_linear_percentiles(qs: tuple[float, ...]) -> None:
    for pts in _samples():
        column = pts[:, 1]
        assert np.array_equal(stats.percentiles(column, qs), np.percentile(column, qs))
        assert stats.percentile(column, qs[0]) == float(np.percentile(column, qs[0]))
        want = np.percentile(pts, qs, axis=0)
        assert np.array_equal(stats.column_percentiles(pts, qs), want)


def test_percentiles_leave_their_input_alone_and_give_nan_for_nan() -> None:
    values = np.array([3.0, np.nan, 1.0, 2.0])
    kept = values.copy()
    assert np.isnan(stats.percentiles(values, (1.0, 99.0))).all()
    assert np.isnan(np.percentile(values, [1.0, 99.0])).all()
    assert np.array_equal(values, kept, equal_nan=True)
    assert stats.percentiles(values[[0, 2, 3]], (50.0,))[0] == 2.0


def test_column_extents_minima_and_finite_rows_equal_numpys() -> None:
    for pts in _samples():
        assert np.array_equal(stats.column_extents(pts), np.ptp(pts, axis=0))
        assert np.array_equal(stats.column_extents(pts[:, :2]), np.ptp(pts[:, :2], axis=0))
        assert np.array_equal(stats.column_minima(pts), pts.min(axis=0))
        holes = pts.copy()
        holes[:: max(1, len(pts) // 5), len(pts) % 3] = np.nan
        holes[len(pts) // 2, 0] = np.inf
        assert np.array_equal(stats.finite_rows(holes), np.isfinite(holes).all(axis=1))
