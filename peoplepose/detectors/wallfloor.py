"""The floor of a view filled by a wall, found where neither fit of :mod:`ground` finds one.

A camera mounted high and pitched down at a wall a few metres away sees the wall in most of
its lower image and the floor, if at all, in a band at the wall's foot too thin for any
plane fit. The wall still fixes the floor's direction: a wall stands upright, so the floor's
normal is the camera's up with the wall's normal taken out (the camera's roll about the view,
a few degrees, stays unknown). Along that up, the floor is the lowest level: where a band of
points off the wall's plane lies as deep as the wall's own lowest points (the floor meets
the wall at its foot), that band is the floor, and the camera's height is its depth below
the camera. Where the wall runs into the image's bottom edge and no such band shows, the
floor is out of view: it is at least as deep as the wall's lowest points, and it is taken
there (people standing against the wall have their feet cut at about that level): the
camera is at least that high, and a floor a little too high measures people a little short,
where the camera's axes (no floor) measure them with the wrong up and height altogether.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.ransac import ransac_plane
from peoplepose.detectors.strip import MAX_CAMERA_HEIGHT_M, FloorSearch, floor_inliers

F64 = npt.NDArray[np.float64]

ANY_TILT_DEG = 180.0  # the wall is looked for among planes of any orientation
MAJORITY = 0.5  # a wall fills the view: it explains at least half of the lower image's points


def wall_floor(pts: F64, search: FloorSearch) -> tuple[F64, float, int] | None:
    """The floor (unit normal towards the camera, offset = camera height, support) of points
    ``pts`` (N, 3) dominated by a wall, or None.

    The wall is the plane of most inliers (``distance_m``) of any orientation; it must be
    steeper than ``max_tilt_deg`` from ``up`` (the camera's up) and explain ``MAJORITY`` of
    ``pts``. The floor's level is the deepest one that ``min_points`` of the points off the
    wall reach, taken when it is at least as deep as the wall's own ``min_points`` deepest
    (less ``distance_m``); else the wall's deepest level (the floor is out of view, no higher
    than that). Refused when points lie below it (:func:`strip.floor_inliers`: more
    than a twentieth of its support), or the camera is not
    ``min_camera_height_m``-``MAX_CAMERA_HEIGHT_M`` above it (the names are ``search``'s).
    """
    distance_m, up, max_tilt_deg, min_camera_height_m, min_points, iterations, seed = search
    if len(pts) < max(3.0, min_points):
        return None
    up = np.asarray(up, np.float64)
    wall = ransac_plane(pts, distance_m, up, ANY_TILT_DEG, 0.0, iterations, seed)
    if wall is None or len(wall.inliers) < MAJORITY * len(pts):
        return None
    if float(wall.normal @ up) >= np.cos(np.radians(max_tilt_deg)):
        return None  # a floor-like plane, not a wall
    normal = up - (up @ wall.normal) * wall.normal
    normal /= np.linalg.norm(normal)
    below = -(pts @ normal)  # depth below the camera along the floor's normal
    on_wall = np.abs(pts @ wall.normal + wall.offset) < distance_m
    off_wall = (pts @ wall.normal + wall.offset) >= distance_m  # between wall and camera
    wall_level = _deepest(below[on_wall], min_points)
    level = _deepest(below[off_wall], min_points)
    if wall_level is None:
        return None
    if level is not None and level >= wall_level - distance_m:
        band = below[off_wall & (np.abs(below - level) < distance_m)]
        height = float(np.median(band))
    else:
        height = wall_level
    if not min_camera_height_m <= height <= MAX_CAMERA_HEIGHT_M:
        return None
    on = floor_inliers(height - below, distance_m)
    return None if on is None else (normal, height, int(np.count_nonzero(on)))


def _deepest(depths: F64, min_points: float) -> float | None:
    """The depth that ``min_points`` of ``depths`` reach (the deepest level so supported:
    fewer stray pixels than that cannot set it), or None when there are fewer."""
    k = int(np.ceil(max(3.0, min_points)))
    if len(depths) < k:
        return None
    return float(np.partition(depths, len(depths) - k)[len(depths) - k])
