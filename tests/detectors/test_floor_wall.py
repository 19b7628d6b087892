"""The floor of a view filled by a wall: a high camera pitched down at the wall in front."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.assignment import match
from peoplepose.detectors import make_detector
from peoplepose.detectors.ground import CAMERA_UP, FloorSettings, ground_plane
from peoplepose.detectors.strip import FloorSearch
from peoplepose.detectors.wallfloor import wall_floor
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames
from peoplepose.synth.families import FAMILIES
from peoplepose.synth.truth import STANDING_VISIBLE

PITCH = np.radians(-10.0)
# the floor's up and the camera's forward in camera coordinates (x right, y down, z forward)
UP = np.array([0.0, -np.cos(PITCH), np.sin(PITCH)])
FORWARD = np.array([0.0, -np.sin(PITCH), np.cos(PITCH)])
HEIGHT_M = 2.3
WALL_M = 3.5


def _world(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """World points (right, ahead, up over the floor) in camera coordinates."""
    ahead = FORWARD - (FORWARD @ UP) * UP
    ahead /= np.linalg.norm(ahead)
    right = np.cross(FORWARD, UP)
    return np.outer(x, right) + np.outer(y, ahead) + np.outer(z - HEIGHT_M, UP)


def _cloud(band_m: float, wall_from_m: float = 0.0, shelf: int = 0) -> np.ndarray:
    """A camera 2.3 m high pitched down 10 deg: a wall 3.5 m ahead seen from ``wall_from_m``
    above the floor up to 2 m, at its foot a floor band ``band_m`` deep, and ``shelf`` points
    of a shelf 0.9 m high, 0.1-0.4 m in front of the wall."""
    rng = np.random.default_rng(0)
    n, k = 2000, int(2000 * band_m)
    pts = np.concatenate(
        [
            _world(rng.uniform(-2, 2, n), np.full(n, WALL_M), rng.uniform(wall_from_m, 2, n)),
            _world(rng.uniform(-2, 2, k), rng.uniform(WALL_M - band_m, WALL_M, k), np.zeros(k)),
            _world(
                rng.uniform(-1, 1, shelf),
                rng.uniform(WALL_M - 0.4, WALL_M - 0.1, shelf),
                np.full(shelf, 0.9),
            ),
        ]
    )
    return pts + rng.normal(0.0, 0.005, pts.shape)


def _floor(pts: np.ndarray) -> tuple[np.ndarray, float, int] | None:
    s = FloorSettings()
    return wall_floor(
        pts, FloorSearch(s.distance_m, CAMERA_UP, s.max_tilt_deg, s.min_camera_height_m, 12, 200, 0)
    )


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))))


def test_a_floor_band_too_thin_for_a_strip_at_the_wall_foot_gives_the_floor() -> None:
    found = _floor(_cloud(0.15))
    assert found is not None
    normal, height, _ = found
    assert height == pytest.approx(HEIGHT_M, abs=0.02)
    assert _angle_deg(normal, UP) < 0.5  # the wall's upright: its normal taken out of up


def test_a_wall_running_out_of_view_puts_the_floor_at_its_lowest_points() -> None:
    # the image's bottom edge cuts the wall 0.3 m above the floor: the camera is at least
    # 2.0 m high, and the floor is taken there
    found = _floor(_cloud(0.0, wall_from_m=0.3))
    assert found is not None
    normal, height, _ = found
    assert height == pytest.approx(HEIGHT_M - 0.3, abs=0.02)
    assert _angle_deg(normal, UP) < 0.5


def test_a_band_above_the_wall_foot_is_not_the_floor() -> None:
    # a shelf 0.6 m above the wall's lowest points: the floor meets the wall at its foot, so
    # the level stays the wall's lowest
    found = _floor(_cloud(0.0, wall_from_m=0.3, shelf=200))
    assert found is not None
    assert found[1] == pytest.approx(HEIGHT_M - 0.3, abs=0.02)


def test_a_wall_filling_less_than_half_the_view_gives_no_floor() -> None:
    rng = np.random.default_rng(1)
    clutter = rng.uniform([-2, -1, 1], [2, 1, 4], (2500, 3))  # no surface at all
    assert _floor(np.concatenate([_cloud(0.15), clutter])) is None


def _true_floor(family: str, seed: int) -> tuple[np.ndarray, float]:
    pose = FAMILIES[family].layout(seed).camera
    rotation, _ = pose.world_to_camera()
    return rotation[:, 2], pose.height_m


@pytest.mark.parametrize(("seed", "short_m"), [(64, 0.12), (75, 0.15), (81, 0.02)])
def test_a_high_camera_facing_a_wall_gets_a_floor_no_higher_than_the_true_one(
    seed: int, short_m: float
) -> None:
    # wall seeds 64, 75: the wall runs out of the image's bottom 0.1 m above the floor; 81:
    # the floor shows in a band at its foot. The up is the wall's (the roll, 0-5 deg, is lost)
    frame = next(iter(render_frames("wall", 1, seed, 10.0))).to_frame()
    assert ground_plane(frame, FloorSettings(wall_floor=False)) is None
    plane = ground_plane(frame)
    assert plane is not None
    normal, height = _true_floor("wall", seed)
    assert height - short_m <= plane.camera_height_m <= height + 0.02
    assert _angle_deg(np.asarray(plane.normal), normal) < 4.5


def test_ppm_finds_the_people_standing_against_a_wall_that_hides_the_floor() -> None:
    # wall seed 64: two people in full view against the wall; on the camera's axes (no
    # floor) ppm found neither
    frame = next(iter(render_frames("wall", 1, 64, 10.0))).to_frame()
    truth = frame_truth(frame)
    standing = [
        k
        for k, pose in enumerate(frame.ground_truth.poses)
        if pose.attributes.get(STANDING_VISIBLE) == "1"
    ]
    assert len(standing) == 2
    found = make_detector("ppm").detect(frame)
    assert found.floor == "fitted"
    paired = {int(pair[0]) for pair in match(truth.positions, found.positions(), 0.5).pairs}
    assert set(standing) <= paired


def test_a_living_room_without_a_floor_in_view_gets_no_wall_floor() -> None:
    # home seed 20: no floor fitted, and no wall fills the lower image (a sofa, a cupboard)
    frame = next(iter(render_frames("home", 1, 20, 10.0))).to_frame()
    assert ground_plane(frame) is None
