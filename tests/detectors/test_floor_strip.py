"""The floor seen only in a strip: an aisle between desk fronts, the foot of a wall."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors.ground import CAMERA_UP, FloorSettings, ground_plane
from peoplepose.detectors.strip import FloorSearch, strip_floor
from peoplepose.synth import render_frames
from peoplepose.synth.families import FAMILIES

PITCH = np.radians(-10.0)
# the floor's up and the camera's forward in camera coordinates (x right, y down, z forward)
UP = np.array([0.0, -np.cos(PITCH), np.sin(PITCH)])
FORWARD = np.array([0.0, -np.sin(PITCH), np.cos(PITCH)])
HEIGHT_M = 2.3


def _cloud(strip_width_m: float, below: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A camera 2.3 m high pitched down 10 deg: a wall 3.5 m ahead and, at its foot, a floor
    strip ``strip_width_m`` deep and 4 m wide, plus ``below`` points 0.5 m under the floor."""
    rng = np.random.default_rng(0)
    right = np.cross(FORWARD, UP)

    def world(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        # world (right, ahead, up over the floor) to camera coordinates
        return np.outer(x, right) + np.outer(y, _ahead()) + np.outer(z - HEIGHT_M, UP)

    n = 2000
    wall = world(rng.uniform(-2, 2, n), np.full(n, 3.5), rng.uniform(0.0, 2.0, n))
    k = int(4000 * strip_width_m)
    floor = world(rng.uniform(-2, 2, k), rng.uniform(3.5 - strip_width_m, 3.5, k), np.zeros(k))
    under = world(rng.uniform(-1, 1, below), np.full(below, 2.5), np.full(below, -0.5))
    pts = np.concatenate([wall, floor, under])
    pts += rng.normal(0.0, 0.005, pts.shape)
    off_wall = pts[np.abs(pts @ _ahead() - 3.5) > 0.05]
    return off_wall, pts


def _ahead() -> np.ndarray:
    """The horizontal direction ahead of the camera (the wall's normal, away from it)."""
    ahead = FORWARD - (FORWARD @ UP) * UP
    return ahead / np.linalg.norm(ahead)


def _strip(rest: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, float, int] | None:
    s = FloorSettings()
    return strip_floor(
        rest,
        pts,
        FloorSearch(s.distance_m, CAMERA_UP, s.max_tilt_deg, s.min_camera_height_m, 12, 200, 0),
    )


def test_a_floor_strip_at_the_foot_of_a_wall_gives_the_floor() -> None:
    found = _strip(*_cloud(0.6))
    assert found is not None
    normal, offset, _ = found
    assert offset == pytest.approx(HEIGHT_M, abs=0.03)
    assert np.degrees(np.arccos(np.clip(normal @ UP, -1, 1))) < 1.5


def test_a_strip_too_narrow_to_fix_its_tilt_gives_no_floor() -> None:
    assert _strip(*_cloud(0.2)) is None


def test_a_strip_with_points_below_it_is_no_floor() -> None:
    assert _strip(*_cloud(0.6, below=300)) is None


def _true_floor(family: str, seed: int) -> tuple[np.ndarray, float]:
    pose = FAMILIES[family].layout(seed).camera
    rotation, _ = pose.world_to_camera()
    return rotation[:, 2], pose.height_m


def test_the_floor_of_an_aisle_between_desk_fronts_is_found() -> None:
    # office seed 20: a level camera facing desk fronts, the floor seen only in an aisle
    frame = next(iter(render_frames("office", 1, 20, 10.0))).to_frame()
    plane = ground_plane(frame)
    normal, height = _true_floor("office", 20)
    assert plane is not None
    assert plane.inlier_fraction < FloorSettings().min_inlier_frac  # under the fit's minimum
    assert plane.camera_height_m == pytest.approx(height, abs=0.05)
    assert np.degrees(np.arccos(np.clip(np.dot(plane.normal, normal), -1, 1))) < 3.0


@pytest.mark.parametrize("seed", [34, 64, 75])
def test_a_high_camera_facing_a_wall_that_hides_the_floor_gets_no_wrong_fit(seed: int) -> None:
    # wall seeds: a camera 2.1-2.6 m high pitched down at a wall filling the lower image,
    # the floor out of view or in a sliver: neither the fit nor the strip gives a wrong floor
    # (the wall's floor, tested in test_floor_wall.py, is off here)
    frame = next(iter(render_frames("wall", 1, seed, 10.0))).to_frame()
    assert ground_plane(frame, FloorSettings(wall_floor=False)) is None


def test_a_plane_tilted_through_patches_of_floor_between_desks_is_no_floor() -> None:
    # office seed 77, third frame: the floor seen only in patches between desk legs and
    # chairs; a plane through them tilts 8 deg off the floor with points below it
    frame = list(render_frames("office", 3, 77, 10.0))[2].to_frame()
    assert ground_plane(frame) is None
