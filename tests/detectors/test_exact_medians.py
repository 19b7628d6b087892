"""The row medians of the wall cut give what numpy's nanmedian gives, bit for bit (a zero's
sign aside: its callers take the magnitude)."""

from __future__ import annotations

import warnings

import numpy as np

from peoplepose.detectors import stats
from peoplepose.detectors.walls import column_steps


def test_row_nanmedians_equal_numpys() -> None:
    rng = np.random.default_rng(9)
    for _ in range(300):
        rows, cols = int(rng.integers(1, 60)), int(rng.integers(1, 12))
        values = (rng.normal(size=(rows, cols)) * rng.uniform(0.001, 3.0)).astype(np.float32)
        pick = rng.random(values.shape)
        values[pick < rng.uniform(0.0, 0.6)] = np.nan
        values[(pick > 0.9) & (pick < 0.95)] = np.float32(0.0)
        values[pick >= 0.95] = np.float32(-0.0)  # signed zeros and ties
        values[rng.random(rows) < 0.1] = np.nan  # rows without any value
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            want = np.nanmedian(values, axis=1)
        got = stats.row_nanmedians(values)
        assert got.dtype == want.dtype == np.float32
        assert np.array_equal(got, want, equal_nan=True)


def test_column_steps_of_a_grazing_wall_with_gaps() -> None:
    wall = (2.0 + 0.1 * np.arange(40)).astype(np.float32)  # 0.1 m more range a column
    wall[[5, 6, 20]] = np.nan
    steps = column_steps(wall)
    assert steps.dtype == np.float32 and np.all(np.isfinite(steps))
    assert np.allclose(steps[10:18], 0.1, atol=1e-5)


def test_column_medians_equal_numpys_along_the_first_axis() -> None:
    rng = np.random.default_rng(10)
    for n in [*range(1, 60), 501, 2000]:
        points = rng.normal(size=(n, 2)) * rng.uniform(0.01, 4.0)
        if n % 3 == 0:
            points = np.round(points, 1)  # ties
        want = np.median(points, axis=0)
        got = np.array([stats.median(points[:, 0]), stats.median(points[:, 1])])
        assert np.array_equal(got, want)
