"""The detectors' faster ways give what the plain ones give, bit for bit."""

from __future__ import annotations

from collections.abc import Iterator

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from peoplepose.detectors import geometry as geo
from peoplepose.detectors import stats
from peoplepose.detectors.fusion.domain import cut_near, nearest_m
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.ground import GroundPlane
from peoplepose.detectors.hog.scan import similarity_labels
from peoplepose.detectors.poses import pose_from_mask
from peoplepose.detectors.ppm import PpmDetector, PpmParams, members_by_label
from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose


def test_median_equals_numpys() -> None:
    rng = np.random.default_rng(3)
    for n in [*range(1, 200), 1001, 4000]:
        for kind in range(4):
            values = rng.normal(size=n) * rng.uniform(0.01, 5.0)
            if kind == 1:
                values = np.round(values, 1)  # ties
            if kind == 2:
                values[rng.integers(0, n)] = np.nan
            if kind == 3:
                values = values.astype(np.float32).astype(np.float64) + 3.0
            got, want = stats.median(values), float(np.median(values))
            assert got == want or (np.isnan(got) and np.isnan(want))
            column = rng.normal(size=(n, 3))[:, 2]  # a strided column, as the callers pass
            assert stats.median(column) == float(np.median(column))


def test_median_and_percentiles_tell_nan_from_infinities_and_overflow_as_numpy() -> None:
    """The median's NaN check (the maximum, in place of numpy's partition at the last index)
    and the percentiles' partition without index 0 give numpy's values, NaN included, with
    infinities of both signs and sums that overflow."""
    rng = np.random.default_rng(11)
    tried = 0
    for n in [*range(1, 60), 301, 2000]:
        for kind in range(5):
            values = rng.normal(size=n)
            spots = rng.integers(0, n, 3)
            if kind == 0:
                values[spots[0]], values[spots[1]] = np.inf, -np.inf
            elif kind == 1:
                values[spots] = 1.5e308  # the sum overflows to inf, then inf - ...
                values[spots[0]] = -np.inf
            elif kind == 2:
                values[spots[0]] = np.nan
                values[spots[1]] = np.inf
            elif kind == 3:
                values[spots[0]] = -np.inf
            got, want = stats.median(values), float(np.median(values))
            assert got == want or (np.isnan(got) and np.isnan(want)), (n, kind)
            for qs in ((1.0, 99.0), (2.0, 98.0), (99.0,), (1.0,), (0.0, 50.0, 100.0)):
                pts = np.column_stack([values, rng.permutation(values), rng.normal(size=n)])
                with np.errstate(invalid="ignore"):
                    assert np.array_equal(
                        stats.percentiles(values, qs), np.percentile(values, qs), equal_nan=True
                    )
                    assert np.array_equal(
                        stats.column_percentiles(pts, qs),
                        np.percentile(pts, qs, axis=0),
                        equal_nan=True,
                    )
            with np.errstate(invalid="ignore", over="ignore"):
                tried += kind < 2 and bool(np.isnan(values.sum())) and not np.isnan(values).any()
    assert tried > 50  # sets whose sum is NaN without a NaN were tried


def _near_cuts(poses: Iterator[PeoplePose], p: FusionParams) -> tuple[int, int]:
    """Asserts that ``cut_near`` cuts each pose exactly when its nearest reading (the
    percentile) is within the near limit; the numbers cut and kept."""
    limit = p.near_range_m + p.near_cut_m
    cut = kept = 0
    for pose in poses:
        want = nearest_m(pose) <= limit
        assert cut_near(pose, p) == want
        cut, kept = cut + want, kept + (not want)
    return cut, kept


def _crops_about_the_limit(p: FusionParams) -> Iterator[PeoplePose]:
    """Crops whose nearest readings lie just either side of the near limit, some at it."""
    limit = p.near_range_m + p.near_cut_m
    rng = np.random.default_rng(5)
    for _ in range(600):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        near = limit + rng.uniform(-0.03, 0.01)
        depth = rng.uniform(near, limit + 0.3, (h, w)).astype(np.float32)
        pick = rng.random(depth.shape)
        depth[pick < rng.uniform(0.0, 0.05)] = np.float32(limit)  # readings at the limit
        depth[pick > 0.95] = np.nan
        depth[(pick > 0.5) & (pick < 0.52)] = 0.0
        user = (rng.random(depth.shape) < rng.uniform(0.2, 1.0)).astype(np.uint8) * 255
        yield PeoplePose(position=(0.0, 0.0, 1.0), depth=depth, user=user)


def test_the_near_cut_equals_the_percentile_against_the_limit() -> None:
    cut, kept = _near_cuts(_crops_about_the_limit(FusionParams()), FusionParams())
    assert cut > 50 and kept > 50  # both sides, ties included, were tried


def _crops_beyond_the_limit(p: FusionParams) -> Iterator[PeoplePose]:
    """Crops whose every reading is beyond the near limit (the shortcut's), and crops with a
    nearer reading under the mask or only outside it (counted the plain way)."""
    limit = p.near_range_m + p.near_cut_m
    rng = np.random.default_rng(9)
    for k in range(300):
        h, w = (int(v) for v in rng.integers(1, 30, 2))
        depth = rng.uniform(limit + 0.0005, limit + 4.0, (h, w)).astype(np.float32)
        depth[rng.random(depth.shape) < 0.2] = np.nan
        user = (rng.random(depth.shape) < 0.6).astype(np.uint8) * 255
        if k % 3 == 1:  # a near reading somewhere in the crop
            depth[rng.integers(0, h), rng.integers(0, w)] = limit - 0.1
        if k % 3 == 2:
            depth[(rng.random(depth.shape) < 0.5)] = limit - 0.01
        yield PeoplePose(position=(0.0, 0.0, 1.0), depth=depth, user=user)


def test_the_near_cut_of_crops_beyond_the_limit_equals_the_percentile() -> None:
    p = FusionParams()
    cut, kept = _near_cuts(_crops_beyond_the_limit(p), p)
    empty = PeoplePose(position=(0.0, 0.0, 1.0), depth=np.full((3, 3), np.nan, np.float32))
    assert not cut_near(empty, p)
    assert cut > 30 and kept > 100


def test_window_labels_number_the_groups_as_scipy_does() -> None:
    rng = np.random.default_rng(1)
    for _ in range(500):
        n = int(rng.integers(1, 40))
        similar = rng.random((n, n)) < rng.uniform(0.0, 0.3)
        similar |= similar.T | np.eye(n, dtype=np.bool_)
        want = connected_components(coo_matrix(similar), directed=False)[1]
        assert np.array_equal(similarity_labels(similar), want)


def test_components_equal_opencvs_default_labelling() -> None:
    rng = np.random.default_rng(2)
    for _ in range(100):
        shape = tuple(int(v) for v in rng.integers(1, 250, 2))
        mask = rng.random(shape) < rng.uniform(0.02, 0.7)
        mask = cv2.dilate(mask.view(np.uint8), np.ones((3, 3), np.uint8)) > 0
        labels, kept, found = geo.components(mask)
        _, want, stats_want, _ = cv2.connectedComponentsWithStats(mask.view(np.uint8))
        assert np.array_equal(labels, want) and np.array_equal(found, stats_want)
        assert kept == list(range(1, len(stats_want)))


def test_the_height_image_is_computed_once_per_plane_and_is_read_only() -> None:
    rng = np.random.default_rng(6)
    depth = rng.uniform(0.5, 6.0, (48, 64)).astype(np.float32)
    frame = Frame(None, depth, CameraModel(52.0, 52.0, 32.0, 24.0, 64, 48))
    plane = GroundPlane((0.0, -0.96, -0.28), 1.2, 100, 0.5)
    other = GroundPlane((0.0, -1.0, 0.0), 1.0, 100, 0.5)
    heights = plane.height_image(frame)
    assert plane.height_image(frame) is heights and not heights.flags.writeable
    assert other.height_image(frame) is not heights
    points = frame.points().reshape(-1, 3).astype(np.float64)
    want = points @ np.asarray(plane.normal) + plane.offset
    assert np.allclose(heights.reshape(-1), want, atol=1e-5)


def test_ppms_masks_on_their_box_equal_the_whole_image_ones() -> None:
    rng = np.random.default_rng(8)
    depth = rng.uniform(0.5, 6.0, (61, 83)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.3] = np.nan
    frame = Frame(None, depth, CameraModel(60.0, 60.0, 41.0, 30.0, 83, 61))
    for step in (1, 2, 3):
        detector = PpmDetector(PpmParams(step_px=step))
        small_shape = depth[::step, ::step].shape
        for _ in range(50):
            flat = np.unique(rng.integers(0, small_shape[0] * small_shape[1], rng.integers(1, 40)))
            small = np.zeros(small_shape, np.uint8)
            small.flat[flat] = 1
            size = (small_shape[1] * step, small_shape[0] * step)
            full = cv2.resize(small, size, interpolation=cv2.INTER_NEAREST)[:61, :83] > 0
            want = pose_from_mask(frame, full & np.isfinite(depth), (0, 0, 1), 1.0)
            crop, box = detector._mask(frame, flat, small_shape)
            got = pose_from_mask(frame, crop, (0, 0, 1), 1.0, None, box)
            assert got.bbox == want.bbox
            assert got.user is not None and want.user is not None
            assert np.array_equal(got.user, want.user)


def test_column_counts_equal_numpys_counts() -> None:
    rng = np.random.default_rng(13)
    for rows in (1, 2, 9, 255, 256, 300):
        for cols in (1, 7, 1000):
            flags = rng.random((rows, cols)) < rng.uniform(0.0, 1.0)
            flags[:, 0] = True  # a column counting every row
            want = np.count_nonzero(flags, axis=0)
            got = stats.column_counts(flags)
            assert np.array_equal(got, want) and got.dtype == want.dtype
            assert np.array_equal(stats.column_counts(flags[:, ::2]), flags[:, ::2].sum(axis=0))
    assert stats.column_counts(np.ones((255, 3), np.bool_)).tolist() == [255] * 3
    for rows in (1999, 2**16 - 1, 2**16):  # RANSAC's scored points: 16-bit counts, then numpy's
        flags = rng.random((rows, 7)) < rng.uniform(0.0, 1.0)
        flags[:, 0] = True
        assert np.array_equal(stats.column_counts(flags), np.count_nonzero(flags, axis=0))


def test_members_by_label_keep_each_labels_pixels_in_order() -> None:
    rng = np.random.default_rng(17)
    for n, top in ((1, 1), (50, 3), (5000, 40), (3000, 2**16 - 1), (3000, 2**16 + 5)):
        pixels = rng.permutation(10 * n)[:n].astype(np.intp)
        labels = rng.integers(0, top + 1, n).astype(np.int32)
        labels[0] = top  # the largest label is there
        got = members_by_label(pixels, labels)
        want = {int(k): pixels[labels == k] for k in np.unique(labels[labels > 0])}
        assert got.keys() == want.keys()
        assert all(np.array_equal(got[k], want[k]) and got[k].dtype == np.intp for k in want)
    assert members_by_label(np.arange(3), np.zeros(3, np.int32)) == {}
