"""The vectorised RANSAC plane: exact on synthetic points, deterministic, orientation-aware."""

from __future__ import annotations

import numpy as np
import pytest
from detector_scenes import real

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.ground import FloorSettings
from peoplepose.detectors.ransac import _cross, ransac_plane

UP = np.array([0.0, -1.0, 0.0])


def floor_and_wall(seed: int = 3) -> tuple[np.ndarray, np.ndarray, float]:
    """Noisy points of a tilted floor (40 %) and a bigger wall (60 %), plus the floor's plane."""
    rng = np.random.default_rng(seed)
    tilt = np.radians(8.0)
    normal = np.array([0.0, -np.cos(tilt), np.sin(tilt)])  # up, leaning towards the camera
    offset = 1.1
    xz = rng.uniform([-2.0, 1.0], [2.0, 6.0], (2000, 2))
    y = (offset + normal[2] * xz[:, 1]) / np.cos(tilt)  # normal . p + offset = 0
    floor = np.stack([xz[:, 0], y, xz[:, 1]], 1) + rng.normal(0, 0.01, (2000, 3))
    wall = np.stack([rng.uniform(-2, 2, 3000), rng.uniform(-1.0, 1.0, 3000), np.full(3000, 4.0)], 1)
    return np.vstack([floor, wall + rng.normal(0, 0.01, (3000, 3))]), normal, offset


def test_ransac_finds_the_floor_within_1_cm_and_1_degree_despite_a_bigger_wall() -> None:
    points, normal, offset = floor_and_wall()
    fit = ransac_plane(points, 0.05, UP, 30.0, 0.2)
    assert fit is not None
    angle = np.degrees(np.arccos(np.clip(fit.normal @ normal, -1, 1)))
    assert angle < 1.0 and abs(fit.offset - offset) < 0.01
    assert 1900 <= len(fit.inliers) <= 2100 and fit.inliers.max() < 2100


def test_ransac_is_deterministic_for_a_seed() -> None:
    points, _, _ = floor_and_wall()
    first, again = (ransac_plane(points, 0.05, UP, 30.0, 0.2, seed=7) for _ in range(2))
    assert first is not None and again is not None
    np.testing.assert_array_equal(first.normal, again.normal)
    np.testing.assert_array_equal(first.inliers, again.inliers)


def test_ransac_returns_none_without_a_plane_of_the_allowed_orientation() -> None:
    points, _, _ = floor_and_wall()
    assert ransac_plane(points[2000:], 0.05, UP, 30.0, 0.2) is None  # the wall only
    assert ransac_plane(points[:2], 0.05, UP, 30.0, 0.2) is None


@pytest.mark.parametrize("name", ["alberto1", "david_arnaud1", "empty_lab"])
def test_numpy_and_open3d_floors_agree_on_real_frames(name: str) -> None:
    ours = geo.ground_plane(real("depth", name))
    theirs = geo.ground_plane(real("depth", name), FloorSettings(method="open3d"))
    assert ours is not None and theirs is not None
    angle = np.degrees(np.arccos(np.clip(np.dot(ours.normal, theirs.normal), -1, 1)))
    assert angle < 1.0 and ours.camera_height_m == pytest.approx(theirs.camera_height_m, abs=0.02)


def test_the_hypotheses_cross_products_are_numpys() -> None:
    rng = np.random.default_rng(11)
    for _ in range(200):
        u, v = rng.normal(size=(50, 3)) * 3, rng.normal(size=(50, 3))
        assert np.array_equal(_cross(u, v), np.cross(u, v))
