"""Session 13's shortcuts for speed give what the plain ways give, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from detector_scenes import real
from test_ransac import UP, floor_and_wall

from peoplepose.detectors import ransac
from peoplepose.detectors.geometry import pixels_to_points
from peoplepose.detectors.ground import (
    ANY_TILT_DEG,
    FloorSettings,
    GroundPlane,
    _off_walls,
    _ransac,
    _walls_and_floor,
    lower_points,
)
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.ppm import PpmDetector, PpmParams
from peoplepose.detectors.stats import column_counts
from peoplepose.detectors.walls import PolarGrid, leading, without_walls
from peoplepose.frame import CameraModel, Frame
from peoplepose.synth import render_frames


def test_a_tighter_search_fits_the_looser_ones_plane_when_its_winner_is_within() -> None:
    points, _, _ = floor_and_wall()
    floor_only = points[:2000]
    loose = ransac.ransac_plane(floor_only, 0.05, UP, ANY_TILT_DEG, 0.2)
    assert loose is not None and ransac.wins_within(loose, UP, 30.0, 0.2)
    tight = ransac.ransac_plane(floor_only, 0.05, UP, 30.0, 0.2)
    assert tight is not None
    assert np.array_equal(tight.normal, loose.normal) and tight.offset == loose.offset
    assert np.array_equal(tight.inliers, loose.inliers)
    wall = ransac.ransac_plane(points[2000:], 0.05, UP, ANY_TILT_DEG, 0.2)
    assert wall is not None and not ransac.wins_within(wall, UP, 30.0, 0.2)


def _same_fit(a: ransac.PlaneFit | None, b: ransac.PlaneFit | None) -> bool:
    if a is None or b is None:
        return a is b
    same = np.array_equal(a.normal, b.normal) and a.offset == b.offset
    return same and np.array_equal(a.inliers, b.inliers)


def _hands_on_the_floor_search_fit(pts: np.ndarray, total: int) -> bool:
    """Whether the wall search handed on a floor; asserts it is the one a search within the
    floor's tilt fits on the points off the walls, and the points are :func:`_off_walls`'s."""
    s = FloorSettings()
    rest, floor = _walls_and_floor(pts, total, s, UP)
    assert np.array_equal(rest, _off_walls(pts, total, s, UP))
    if floor is not None:
        assert _same_fit(floor, _ransac(rest, s, UP, s.max_tilt_deg))
    return floor is not None


def test_the_wall_search_hands_on_the_floor_beside_a_bigger_wall() -> None:
    points, _, _ = floor_and_wall()
    assert _hands_on_the_floor_search_fit(points, len(points))


def test_the_wall_search_hands_on_the_floor_search_fit_on_the_real_frames() -> None:
    s = FloorSettings()
    handed = 0
    for folder, name in (("depth", "alberto1"), ("depth", "david_arnaud1"), ("height", "height01")):
        pts, total = lower_points(real(folder, name), s.lower_frac, s.step)
        handed += _hands_on_the_floor_search_fit(pts, total)
    assert handed >= 1


class _Plain(PpmDetector):
    """ppm judging every group, however low (the way before the height shortcut)."""

    judged = 0

    def _lowest_top(self, seated: bool) -> float:
        return -np.inf

    def _pose(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        type(self).judged += 1
        return super()._pose(*args, **kwargs)


class _Fast(_Plain):
    """ppm as it runs, counting the groups it judges."""

    judged = 0

    def _lowest_top(self, seated: bool) -> float:
        return PpmDetector._lowest_top(self, seated)


def _poses(detector: PpmDetector, frames: list[Frame]) -> list[tuple[object, ...]]:
    out = []
    for frame in frames:
        frame.cache.clear()
        for pose in detector.detect(frame).poses:
            attributes = tuple(sorted(pose.attributes.items()))
            out.append((tuple(map(float, pose.position)), pose.bbox, attributes))
    return out


@pytest.mark.parametrize("params", [PpmParams(), PpmParams(split_heads=True, seated_pass=True)])
def test_ppm_skipping_groups_below_a_persons_height_finds_the_same_people(
    params: PpmParams,
) -> None:
    frames = [f.to_frame() for scene in ("office", "home") for f in render_frames(scene, 2, 1, 5.0)]
    _Plain.judged = _Fast.judged = 0
    assert _poses(_Fast(params), frames) == _poses(_Plain(params), frames)
    assert _Fast.judged < _Plain.judged  # groups were skipped


def test_the_floor_basis_is_the_stacked_axes_made_once() -> None:
    plane = GroundPlane((0.0, -0.96, -0.28), 1.2, 100, 0.5)
    basis = plane.floor_basis()
    assert np.array_equal(basis, np.stack(plane.axes(), 1)) and not basis.flags.writeable
    assert plane.floor_basis() is basis
    points = np.random.default_rng(2).normal(size=(50, 3))
    ground, heights = floor_coordinates(points, plane)
    want = points @ np.stack(plane.axes(), 1)
    assert np.array_equal(ground, want[:, :2]) and np.array_equal(heights, want[:, 2] + 1.2)


def test_the_wall_cut_keeps_every_point_when_no_group_is_bigger_than_a_person() -> None:
    """A person-sized group seen at the image's top edge (a backdrop) is not cut: every
    point stays and no cell is a wall's, the full cut's answer for groups too small."""
    grid = PolarGrid(200, 200, 0.0, 15.0, 60.0, 1)
    rows, cols = np.meshgrid(np.arange(40, 43), np.arange(100, 103), indexing="ij")
    cells = np.repeat((rows * grid.angle_bins + cols).reshape(-1), 20)
    occupied = np.bincount(cells, minlength=200 * 200) > 5
    ranges = (cells // grid.angle_bins * grid.bin_m + 0.03).astype(np.float32)
    heights = np.linspace(0.1, 1.8, len(cells)).astype(np.float32)
    backdrop = np.zeros(len(cells), np.bool_)
    backdrop[:10] = True  # seen at the top edge
    pixels = np.arange(len(cells))
    keep, walls = without_walls(
        grid,
        occupied,
        (cells, ranges, heights),
        backdrop,
        (1.0, 0.6),
        np.zeros(0, np.intp),
        (pixels, (60, 80)),
        np.zeros(len(cells), np.bool_),
    )
    assert keep.all() and len(keep) == len(cells) and not walls.any()


def test_leading_with_the_callers_count_equals_its_own() -> None:
    rng = np.random.default_rng(12)
    near = rng.normal(0.2, 0.2, (9, 500)).astype(np.float32)
    near[rng.random(near.shape) < 0.3] = np.nan
    limits = rng.uniform(0.0, 0.4, 500).astype(np.float32)
    count = column_counts(np.isfinite(near))
    assert np.array_equal(leading(near, limits, count), leading(near, limits))


def test_pixels_to_points_equal_the_frames_reprojection() -> None:
    rng = np.random.default_rng(14)
    depth = rng.uniform(0.5, 6.0, (48, 64)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.2] = np.nan
    frame = Frame(None, depth, CameraModel(52.5, 51.0, 31.7, 24.2, 64, 48))
    ys, xs = np.nonzero(rng.random(depth.shape) < 0.5)
    got = pixels_to_points(frame, xs, ys)
    z = depth[ys, xs].astype(np.float64)
    want = np.stack([(xs - 31.7) / 52.5 * z, (ys - 24.2) / 51.0 * z, z], 1)
    assert np.array_equal(got, want, equal_nan=True)
