"""The wall cut's column work: the wall's range (its readings' mean, averaged over columns,
without a body cut by the top edge) bridged over gaps, its change a column, and the
neighbours' leads a point is judged by."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.walls import (
    bridged,
    column_means,
    column_medians,
    column_steps,
    leading,
    neighbours_lead,
    smoothed,
    without_bodies,
)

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


def test_most_neighbours_and_their_mean_must_lead_a_stray_reading_or_an_edge_do_not() -> None:
    shape = (4, 6)
    image = np.zeros(shape, np.float32)
    image[:, 3:] = 0.3  # a body's front 0.3 m ahead of the wall, right of column 3
    image[1, 1] = 0.3  # one stray reading of the wall
    pixels = np.arange(image.size)
    limits = np.full(image.size, 0.15, np.float32)
    near = neighbours_lead(image.reshape(-1), pixels, shape)
    assert near.shape == (9, image.size)
    ahead = leading(near, limits).reshape(shape)
    assert not ahead[1, 1]
    inner = ahead[1:3]  # rows whose neighbours are all inside the image
    assert np.all(inner[:, 3:]) and not np.any(inner[:, :3])
    # points with no value (NaN) are left out of their neighbours'
    image[0, :] = NAN
    near = neighbours_lead(image.reshape(-1), pixels, shape)
    assert leading(near, limits).reshape(shape)[1, 4]
    assert not leading(near, limits).reshape(shape)[1, 0]
    assert not leading(near, limits + 0.2).any()
    # a majority just over the limit whose mean is pulled under it by the rest does not lead
    lead = np.array([[0.16] * 5 + [-0.2] * 4], np.float32).T
    assert not leading(lead, np.full(1, 0.15, np.float32)).any()


def test_a_columns_wall_range_is_the_mean_of_its_rounded_readings_not_their_median() -> None:
    # a wall 6 m away, midway between two of the 1/8 px disparity steps (0.114 m apart there),
    # read with the sensor's 0.063 px noise: the median snaps to a step, the mean does not
    rng = np.random.default_rng(0)
    step = 6.0**2 * 0.125 / (525.0 * 0.075)
    noise = 6.0**2 * 0.063 / (525.0 * 0.075)
    wall = (round(6.0 / step) + 0.5) * step
    readings = np.round((wall + rng.normal(0, noise, 400)) / step) * step
    readings = np.r_[readings, np.full(20, 5.7)].astype(np.float32)  # a head at the top edge
    columns = np.zeros(len(readings), np.intp)
    medians = column_medians(columns, readings, 2)
    means, count = column_means(columns, readings, medians)
    assert abs(float(means[0]) - wall) < 0.015 < 0.04 < abs(float(medians[0]) - wall)
    assert 380 <= count[0] <= 400  # the head's readings are beyond one reading's spread
    assert np.isnan(means[1]) and np.isnan(count[1])


def test_the_wall_range_is_averaged_over_neighbouring_columns_keeping_its_slope() -> None:
    wall = (5.0 + 0.02 * np.arange(9)).astype(np.float32)
    wall[4] += 0.1  # one noisy column
    count = np.full(9, 2.0, np.float32)
    out, readings = smoothed(wall, count)
    assert abs(float(out[4]) - 5.08) < 0.03  # the noise shrinks five-fold
    assert np.allclose(out[2:7] - 0.02 * np.arange(2, 7), out[2] - 0.04, atol=0.021)
    assert readings[4] == 10.0 and readings[0] == 6.0  # the window's readings
    wall[6] = NAN
    out, readings = smoothed(wall, count)
    assert np.isnan(out[6]) and np.isnan(readings[6]) and np.isfinite(out[5])


def test_a_body_cut_by_the_top_edge_is_left_out_of_the_walls_range() -> None:
    column = np.radians(0.3)  # 1.6 cm a column at 3 m
    wall = np.full(60, 3.1, np.float32)
    wall[20:45] = 2.85  # a torso 0.4 m wide seen at the top edge, 0.25 m before the wall
    none_sure = np.zeros(60, np.bool_)
    out = without_bodies(wall, none_sure, column, 1.0)
    assert np.all(np.isnan(out[20:45])) and np.all(out[:20] == 3.1) and np.all(out[45:] == 3.1)
    # a wall seen above anyone there: the nearer range is the wall's (a pillar)
    sure = none_sure.copy()
    sure[30] = True
    assert np.array_equal(without_bodies(wall, sure, column, 1.0), wall)
    # wider than a person: a wall
    assert np.array_equal(without_bodies(wall, none_sure, column, 0.3), wall)
    # a grazing wall's range only grows; a corner's dips but does not come back
    grazing = (2.0 + 0.1 * np.arange(60)).astype(np.float32)
    assert np.array_equal(without_bodies(grazing, none_sure, column, 1.0), grazing)
    corner = np.r_[np.full(30, 3.1), np.full(30, 2.6)].astype(np.float32)
    assert np.array_equal(without_bodies(corner, none_sure, column, 1.0), corner)


def test_neighbours_leads_gathered_from_the_padded_image_equal_a_pixel_by_pixel_lookup() -> None:
    rng = np.random.default_rng(3)
    h, w = 9, 13
    pixels = np.sort(rng.choice(h * w, 70, replace=False))  # some pixels without a value
    values = rng.normal(size=len(pixels)).astype(np.float32)
    judged = np.sort(rng.choice(len(pixels), 40, replace=False))
    near = neighbours_lead(values, pixels, (h, w), judged)
    value_at = dict(zip(pixels.tolist(), values.tolist(), strict=True))
    plain = np.full((9, len(judged)), NAN, np.float32)
    for j, point in enumerate(pixels[judged].tolist()):
        row, col = divmod(point, w)
        for k, (dr, dc) in enumerate((dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)):
            r, c = row + dr, col + dc
            if 0 <= r < h and 0 <= c < w and r * w + c in value_at:
                plain[k, j] = value_at[r * w + c]
    assert near.dtype == np.float32
    np.testing.assert_array_equal(near, plain)  # NaN where the plain lookup found none
    np.testing.assert_array_equal(neighbours_lead(values, pixels, (h, w))[:, judged], near)
