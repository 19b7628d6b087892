"""The wall cut's column work: the wall's range bridged over gaps, its change a column, and
the neighbours' median a point is judged by."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.walls import bridged, column_steps, neighbours_ahead

NAN = np.nan


def test_a_gap_as_wide_as_a_person_is_bridged_and_a_wider_one_or_an_open_end_is_not() -> None:
    wall = np.array([NAN, 5.0, NAN, NAN, 5.3, NAN], np.float32)
    narrow = bridged(wall, np.radians(0.3), 1.0)  # 3 columns at 5 m: 0.08 m
    assert np.allclose(narrow[1:5], [5.0, 5.1, 5.2, 5.3])
    assert np.isnan(narrow[0]) and np.isnan(narrow[5])  # nothing to interpolate from
    wide = bridged(wall, 0.1, 1.0)  # 3 columns of 0.1 rad at 5 m: 1.5 m, wider than a person
    assert np.isnan(wide[2]) and np.isnan(wide[3])


def test_the_change_a_column_is_a_grazing_walls_slope_not_a_columns_rounding() -> None:
    grazing = (4.0 + 0.1 * np.arange(12)).astype(np.float32)
    assert np.allclose(column_steps(grazing), 0.1, atol=1e-5)
    # a wall facing the camera whose columns round to one of two steps 0.11 m apart
    rounded = np.array([5.0, 5.11, 5.0, 5.0, 5.11, 5.0, 5.0, 5.11, 5.0, 5.0], np.float32)
    assert float(column_steps(rounded).max()) < 0.03
    assert column_steps(np.full(5, NAN, np.float32)).tolist() == [0.0] * 5


def test_the_neighbours_median_ignores_one_stray_reading_and_keeps_an_edge() -> None:
    shape = (4, 6)
    image = np.zeros(shape, np.float32)
    image[:, 3:] = 0.3  # a body's front 0.3 m ahead of the wall, right of column 3
    image[1, 1] = 0.3  # one stray reading of the wall
    pixels = np.arange(image.size)
    limits = np.full(image.size, 0.15, np.float32)
    ahead = neighbours_ahead(image.reshape(-1), limits, pixels, shape).reshape(shape)
    assert not ahead[1, 1]
    inner = ahead[1:3]  # rows whose neighbours are all inside the image
    assert np.all(inner[:, 3:]) and not np.any(inner[:, :3])
    # points with no value (NaN) are left out of their neighbours' medians
    image[0, :] = NAN
    ahead = neighbours_ahead(image.reshape(-1), limits, pixels, shape).reshape(shape)
    assert ahead[1, 4] and not ahead[1, 0]
    assert not neighbours_ahead(image.reshape(-1), limits + 0.2, pixels, shape).any()
