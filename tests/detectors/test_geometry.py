"""Shared geometry: ground plane, depth Canny + flood fill, components, clustering."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from detector_scenes import CAMERA_HEIGHT, box_scene, real

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.ground import FloorSettings
from peoplepose.frame import CameraModel, Frame


def test_ground_plane_of_a_flat_floor_is_exact_and_cached() -> None:
    frame = box_scene()
    plane = geo.ground_plane(frame)
    assert plane is not None and plane.found
    np.testing.assert_allclose(plane.normal, (0.0, -1.0, 0.0), atol=5e-3)
    assert plane.camera_height_m == pytest.approx(CAMERA_HEIGHT, abs=5e-3)
    assert 0.0 < plane.inlier_fraction <= 1.0
    assert geo.ground_plane(frame) is plane
    heights = plane.height_image(frame)
    assert np.nanmax(np.abs(heights[-5:, :])) < 0.02


def test_ground_plane_is_reproducible_on_real_data() -> None:
    planes = [geo.ground_plane(real("depth", "alberto1")) for _ in range(2)]
    assert planes[0] is not None and planes[0] == planes[1]
    assert planes[0].camera_height_m == pytest.approx(1.0, abs=0.1)


def test_ground_plane_skips_a_wall_to_find_the_floor() -> None:
    plane = geo.ground_plane(real("depth", "empty_lab"))
    assert plane is not None
    assert np.degrees(np.arccos(-plane.normal[1])) < 30


def test_no_floor_is_logged_and_returns_none(caplog: pytest.LogCaptureFixture) -> None:
    # a wall filling the view, no floor: without the wall's floor (:mod:`wallfloor`), none
    frame = box_scene(person=False, floor=False, wall_z=3.0)
    with caplog.at_level(logging.INFO, logger="peoplepose.detectors.ground"):
        assert geo.ground_plane(frame, FloorSettings(wall_floor=False)) is None
    assert "no ground plane" in caplog.text
    fallback = geo.GroundPlane.camera_axes(1.2)
    assert not fallback.found and fallback.heights([[0.0, 1.2, 3.0]])[0] == pytest.approx(0.0)


def test_flood_fill_from_the_person_stops_at_its_depth_edges() -> None:
    frame = box_scene()
    assert frame.labels is not None
    ys, xs = np.nonzero(frame.labels)
    mask = geo.flood_fill(frame, (int(xs.mean()), int(ys.mean())))
    assert mask is not None
    inside = mask & (frame.labels > 0)
    assert inside.sum() > 0.7 * (frame.labels > 0).sum()
    assert frame.depth is not None
    assert not (mask & (frame.depth == 8.0)).any()  # the wall behind: a depth edge away
    assert geo.flood_fill(frame, (2, 2)) is not None  # the wall is a region of its own
    assert geo.depth_canny(frame) is geo.depth_canny(frame)


def test_components_keep_only_big_blobs() -> None:
    image = np.zeros((20, 20), np.uint8)
    image[1:3, 1:3] = 1
    image[10:20, 10:20] = 1
    labels, kept, stats = geo.components(image, min_px=10)
    assert len(kept) == 1 and stats[kept[0], 4] == 100
    assert labels[15, 15] == kept[0]


def test_euclidean_clusters_split_at_the_tolerance() -> None:
    line = np.zeros((10, 3))
    line[:, 0] = np.arange(10) * 0.05
    far = line + np.array([2.0, 0.0, 0.0])
    labels = geo.euclidean_clusters(np.vstack([line, far]), 0.1)
    assert len(set(labels[:10])) == 1 and len(set(labels[10:])) == 1
    assert labels[0] != labels[10]


def test_sampled_points_match_the_full_reprojection() -> None:
    frame = box_scene()
    half = geo.sampled_points(frame, 2)
    np.testing.assert_allclose(half, frame.points()[::2, ::2])
    assert geo.sampled_points(frame, 2) is half


def test_mask_pixels_are_numpys_nonzero_in_raster_order() -> None:
    rng = np.random.default_rng(3)
    for shape in ((1, 1), (7, 3), (40, 25), (120, 90)):
        boolean = rng.random(shape) < 0.4
        for mask in (boolean, np.where(boolean, np.uint8(255), np.uint8(0))):
            rows, cols = geo.mask_pixels(mask)
            want = np.nonzero(mask)
            assert np.array_equal(rows, want[0]) and np.array_equal(cols, want[1])
            flat = geo.mask_indices(mask)
            assert np.array_equal(flat, np.flatnonzero(mask))
            picked = geo.index_pixels(flat[::3], shape[1])
            assert np.array_equal(picked[0], want[0][::3]) and np.array_equal(
                picked[1], want[1][::3]
            )
    assert geo.mask_pixels(np.zeros((4, 5), np.bool_))[0].size == 0


def test_pixels_to_points_is_the_pinhole_reprojection() -> None:
    rng = np.random.default_rng(4)
    camera = CameraModel(523.3, 521.7, 318.2, 240.9, 64, 48)
    depth = rng.uniform(0.5, 6.0, (48, 64)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.1] = np.nan
    xs, ys = rng.integers(0, 64, 500), rng.integers(0, 48, 500)
    z = depth[ys, xs].astype(np.float64)
    want = np.stack([(xs - 318.2) / 523.3 * z, (ys - 240.9) / 521.7 * z, z], axis=-1)
    got = geo.pixels_to_points(Frame(None, depth, camera), xs, ys)
    assert np.array_equal(got, want, equal_nan=True)
