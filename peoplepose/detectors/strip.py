"""A floor seen only in a strip, found where the frame's fit finds none (see :func:`strip_floor`).

A camera high and pitched down at a wall a few metres away, or a level one facing the fronts
of desks, sees the floor only in a strip: at the foot of the wall, or in an aisle. Too few
points for the fit of :mod:`ground`, and a strip fixes a plane badly: with the fit's inlier
distance, a plane through a narrow strip can swing about the strip's long axis and still
gather its points. Fitted with the sensor's own noise as the inlier distance instead, the
strip's plane is the floor's; it is taken only when it is a floor: the lowest surface in
view (nothing stands below a floor), with the camera a plausible height above it, and wide
enough to fix the plane's tilt across it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.ransac import BELOW_SIGMAS, ransac_plane

F64 = npt.NDArray[np.float64]

STRIP_DISTANCE_M = 0.02  # a Kinect's depth noise (1.5e-3 z^2) at 3.6 m, a strip's range (sensor)
MAX_CAMERA_HEIGHT_M = 3.0  # the highest camera (2.8 m) and slack: a ceiling mount
MIN_WIDTH_M = 0.4  # a strip narrower (5-95 % of its points across) tilts freely about its
# length; an aisle a person walks along is at least a shoulder width (body)
OUTLIER_FRAC = 0.05  # nothing stands under a floor: of a strip's own points, this share below it
# (the sensor's stray pixels) at most; a plane tilted through patches of floor has more


class FloorSearch(NamedTuple):
    """What a fallback floor (the strip's, the wall's) is searched with."""

    distance_m: float  # a floor point's distance from the floor at most
    up: F64  # the camera's up
    max_tilt_deg: float  # the floor's tilt from ``up`` at most
    min_camera_height_m: float  # the camera at least this high over the floor
    min_points: float  # the floor's least support
    iterations: int  # RANSAC's
    seed: int  # RANSAC's


def strip_floor(rest: F64, pts: F64, search: FloorSearch) -> tuple[F64, float, int] | None:
    """The floor (unit normal towards the camera, offset = camera height, inliers among
    ``pts``) fitted on ``rest`` (the points off the walls) with ``STRIP_DISTANCE_M``, or None.

    Taken when at least ``search.min_points`` of ``pts`` are within ``search.distance_m`` of
    it, at most ``OUTLIER_FRAC`` as many lie ``BELOW_SIGMAS`` inlier distances below it, the
    camera is between ``search.min_camera_height_m`` and ``MAX_CAMERA_HEIGHT_M`` above it, and
    its points are at least ``MIN_WIDTH_M`` across.
    """
    s = search
    fit = ransac_plane(
        rest, STRIP_DISTANCE_M, s.up, s.max_tilt_deg, s.min_camera_height_m, s.iterations, s.seed
    )
    if fit is None or fit.offset > MAX_CAMERA_HEIGHT_M:
        return None
    on = floor_inliers(pts @ fit.normal + fit.offset, s.distance_m)
    support = 0 if on is None else int(np.count_nonzero(on))
    if on is None or support < s.min_points:
        return None
    if _width(pts[on], fit.normal) < MIN_WIDTH_M:
        return None
    return fit.normal, fit.offset, support


def floor_inliers(heights: F64, distance_m: float) -> npt.NDArray[np.bool_] | None:
    """Per point (``heights`` over a candidate floor), True within ``distance_m`` of it; None
    when more than ``OUTLIER_FRAC`` as many lie ``BELOW_SIGMAS`` inlier distances below it:
    nothing stands under a floor."""
    on: npt.NDArray[np.bool_] = np.abs(heights) < distance_m
    below = int(np.count_nonzero(heights < -BELOW_SIGMAS * distance_m))
    return None if below > OUTLIER_FRAC * max(int(np.count_nonzero(on)), 1) else on


def _width(points: F64, normal: F64) -> float:
    """The extent across a strip of points on a plane of ``normal``: 5-95 % of them along the
    in-plane direction of least spread."""
    flat = points - points.mean(axis=0)
    flat -= np.outer(flat @ normal, normal)
    _, _, axes = np.linalg.svd(flat, full_matrices=False)
    across = flat @ axes[1]
    return float(np.percentile(across, 95) - np.percentile(across, 5))
