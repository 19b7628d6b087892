"""The ground plane of one frame: a RANSAC floor below the camera, the lowest one in view.

The floor's normal makes the camera's pitch (and roll) with the camera's up axis, whatever
the camera's height: a camera pitched down 45 deg sees it 45 deg off its up axis, and walls
stand at 90 deg to it. Of the planes within ``max_tilt_deg`` of the camera's up, the one with
most inliers is fitted first, also among the points off the walls that dominate the lower
image (a slab through a wall can outvote a floor seen in a strip). When a floor's worth of
points lies below it, it is a desk, a seat or a table top (above the floor, never below): the
lowest level parallel to it that enough points reach (legs, chairs and people stand on the
floor) takes its place, refitted where it is a floor's worth, else at that level. Where no
floor is fitted, one seen only in a strip may be (:mod:`strip`), else one below a wall that
fills the view (:mod:`wallfloor`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.cache import cache_of
from peoplepose.detectors.ransac import BELOW_SIGMAS, PlaneFit, ransac_plane, wins_within
from peoplepose.detectors.strip import FloorSearch, strip_floor
from peoplepose.detectors.wallfloor import wall_floor
from peoplepose.frame import Frame

log = logging.getLogger(__name__)

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]

CAMERA_UP = np.array([0.0, -1.0, 0.0])
MAX_PLANES = 3
PARALLEL_DEG = 8.0  # a lower plane this close in direction is the same kind of surface
MAJORITY = 0.5  # a floor explaining this share of the points leaves no wall room to outvote it
WALL_TIE = 0.9  # a fit on every point that explains this share of the best stays
ANY_TILT_DEG = 180.0  # the walls-first search takes planes of any orientation


@dataclass(frozen=True)
class FloorSettings:
    """How a frame's floor is fitted (see :func:`ground_plane`); hashable, a cache key."""

    distance_m: float = 0.05  # inlier distance: a Kinect's depth noise at 4-5 m (sensor)
    lower_frac: float = 0.5  # the floor is below the horizon: the lower image (any pitch <= 0)
    step: int = 8  # pixel step: 2400 points at 640x480, plenty for a plane
    max_tilt_deg: float = 60.0  # pitches down to 45 deg plus roll; walls stand at 90 deg
    min_camera_height_m: float = 0.2  # a robot's lowest camera (the 0.3 m, less slack)
    min_inlier_frac: float = 0.05  # of the lower image: a floor seen in part still counts
    min_level_frac: float = 0.005  # of the lower image: the floor between desk legs and chairs
    iterations: int = 200  # RANSAC hypotheses (it stops early once 60 % are explained)
    seed: int = 0  # fixed: the same frame gives the same floor
    method: str = "numpy"  # or "open3d" (segment_plane, several times slower)
    wall_floor: bool = True  # where no floor is fitted, one from a wall filling the view


@dataclass(frozen=True)
class GroundPlane:
    """The floor: unit ``normal`` pointing up (towards the camera), ``offset`` so that
    ``normal . p + offset`` is a point's height above the floor in metres."""

    normal: tuple[float, float, float]
    offset: float
    inliers: int
    inlier_fraction: float
    found: bool = True

    @property
    def camera_height_m(self) -> float:
        """Height of the camera's optical centre above the floor."""
        return self.offset

    @property
    def tilt_deg(self) -> float:
        """Angle between the floor's normal and the camera's up axis (the camera's pitch)."""
        return float(np.degrees(np.arccos(np.clip(-self.normal[1], -1.0, 1.0))))

    @classmethod
    def camera_axes(cls, camera_height_m: float) -> GroundPlane:
        """The fallback when no floor is seen: up = -y of the camera, floor at the given height."""
        return cls((0.0, -1.0, 0.0), camera_height_m, 0, 0.0, found=False)

    def heights(self, points: npt.ArrayLike) -> F64:
        """Heights above the floor of points (..., 3)."""
        heights: F64 = np.asarray(points, np.float64) @ np.asarray(self.normal) + self.offset
        return heights

    def height_image(self, frame: Frame) -> F32:
        """Height above the floor of every pixel (HxW float32, NaN without depth); cached per
        frame and plane (read-only: every detector on the frame shares it)."""
        cached = cache_of(frame).heights
        key = (self.normal, self.offset)
        if key not in cached:
            heights = _depth_along(frame, self.normal)
            heights += np.float32(self.offset)
            heights.setflags(write=False)
            cached[key] = heights
        return cached[key]

    def forward_image(self, frame: Frame) -> F32:
        """Distance of every pixel along the floor's forward axis (HxW float32, NaN without
        depth): the same down a standing body's height, where a camera pitched down reads its
        legs deeper than its chest; cached per frame and plane (read-only)."""
        cached = cache_of(frame).forward
        if self.normal not in cached:
            ranges = _depth_along(frame, tuple(self.axes()[1]))
            ranges.setflags(write=False)
            cached[self.normal] = ranges
        return cached[self.normal]

    def axes(self) -> tuple[F64, F64, F64]:
        """(right, forward, up) unit vectors of the floor frame in camera coordinates."""
        return self._axes

    def floor_basis(self) -> F64:
        """The (right, forward, up) axes as the columns of one 3x3 matrix: points (N, 3) times
        it are floor coordinates (computed once per plane; read-only: shared)."""
        return self._basis

    @cached_property
    def _basis(self) -> F64:
        basis = np.stack(self.axes(), 1)
        basis.setflags(write=False)
        return basis

    @cached_property
    def _axes(self) -> tuple[F64, F64, F64]:
        """The floor frame's axes, computed once per plane (read-only arrays: shared)."""
        up = np.array(self.normal, np.float64)
        forward = np.array([0.0, 0.0, 1.0]) - up[2] * up
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, up)
        for axis in (right, forward, up):
            axis.setflags(write=False)
        return right, forward, up


def depth_of(frame: Frame) -> F32:
    """The frame's depth (metres, NaN = none); a frame without depth is a caller's error."""
    if frame.depth is None:
        msg = f"frame {frame.frame_id!r} has no depth"
        raise ValueError(msg)
    return frame.depth


def lower_points(frame: Frame, lower_frac: float, step: int) -> tuple[F64, int]:
    """Points (N, 3) of every ``step``-th pixel below ``lower_frac``, and that grid's size."""
    depth = depth_of(frame)
    row0 = int(depth.shape[0] * lower_frac)
    ray_x, ray_y = frame.camera.rays
    z = depth[row0::step, ::step]
    valid = np.isfinite(z)
    zv = z[valid]
    pts = np.stack(
        [ray_x[row0::step, ::step][valid] * zv, ray_y[row0::step, ::step][valid] * zv, zv], 1
    ).astype(np.float64)
    return pts, z.size


def ground_plane(frame: Frame, settings: FloorSettings | None = None) -> GroundPlane | None:
    """The frame's floor fitted with ``settings`` (defaults: :class:`FloorSettings`); cached.

    Fitted on every ``step``-th pixel of the rows below ``lower_frac`` of the height, with a
    fixed RANSAC seed (reproducible). Accepted only when its normal is within
    ``max_tilt_deg`` of the camera's up and the camera is at least ``min_camera_height_m``
    above it; the inlier fraction is over the pixels of that lower part. None (logged) when
    no floor is seen.

    ``method="numpy"`` (default) is :func:`ransac.ransac_plane`: it tests the orientation of
    each hypothesis before scoring it (so a wall never wins), exits early and refines by least
    squares, about 1 ms a frame; where it finds no floor, a floor seen only in a strip (at the
    foot of a wall, in an aisle between desks) is looked for (:mod:`strip`), and where none is
    either, with ``wall_floor``, the floor of a view filled by a wall (:mod:`wallfloor`).
    ``method="open3d"`` is Open3D's ``segment_plane`` (``iterations`` always run, then walls
    removed and refitted), several times slower.
    """
    s = settings or FloorSettings()
    planes = cache_of(frame).planes
    if s in planes:
        return planes[s]
    pts, total = lower_points(frame, s.lower_frac, s.step)
    plane = None
    if len(pts) < max(3, s.min_inlier_frac * total):
        log.info(
            "frame %r: no ground plane (%d points in the lower image)", frame.frame_id, len(pts)
        )
    elif s.method == "open3d":
        fitted = _fit_open3d(frame, pts, total, s)
        plane = None if fitted is None else _lowest(pts, total, s, fitted)
    else:
        fitted = _fit_numpy(pts, total, s, CAMERA_UP)
        plane = _strip(pts, total, s) if fitted is None else _lowest(pts, total, s, fitted)
        if plane is None and fitted is None and s.wall_floor:
            plane = _wall(pts, total, s)
        if plane is None:
            log.info("frame %r: no ground plane", frame.frame_id)
    planes[s] = plane
    return plane


def _fit_numpy(pts: F64, total: int, s: FloorSettings, up: F64) -> GroundPlane | None:
    """The floor-oriented plane of most inliers; where it leaves most points unexplained
    (room for steep planes that dominate them, see :func:`_off_walls`), the one fitted on the
    points off those planes unless the first explains nearly as many (``WALL_TIE``) of them."""
    fit = _ransac(pts, s, up, s.max_tilt_deg)
    if fit is None or len(fit.inliers) < MAJORITY * len(pts):
        rest, floor = _walls_and_floor(pts, total, s, up)
        support = 0 if fit is None else _support(rest, fit, s)
        off = None
        if len(rest) < len(pts):  # the wall search's last plane, when it is this search's
            off = floor if floor is not None else _ransac(rest, s, up, s.max_tilt_deg)
        off_support = 0 if off is None else _support(rest, off, s)
        if support < WALL_TIE * off_support:
            fit = off
        elif fit is not None and support < s.min_inlier_frac * total:
            return None
    if fit is None or len(fit.inliers) < s.min_inlier_frac * total:
        return None
    normal = (float(fit.normal[0]), float(fit.normal[1]), float(fit.normal[2]))
    inliers = _support(pts, fit, s)
    return GroundPlane(normal, fit.offset, inliers, inliers / total)


def _strip(pts: F64, total: int, s: FloorSettings) -> GroundPlane | None:
    """Where no floor is fitted, the floor seen only in a strip beside a wall or desk fronts
    (:func:`strip.strip_floor`), of at least ``min_level_frac`` of the lower image."""
    found = strip_floor(_off_walls(pts, total, s, CAMERA_UP), pts, _fallback_search(s, total))
    return _found(found, total)


def _wall(pts: F64, total: int, s: FloorSettings) -> GroundPlane | None:
    """Where neither fit finds a floor, the floor of a view filled by a wall
    (:func:`wallfloor.wall_floor`), its level reached by ``min_level_frac`` of the lower image."""
    return _found(wall_floor(pts, _fallback_search(s, total)), total)


def _fallback_search(s: FloorSettings, total: int) -> FloorSearch:
    """What the fallback floors (strip, wall) are searched with: the settings' inlier
    distance, tilt limit, least camera height and RANSAC's, the camera's up, and the support
    they need (``min_level_frac`` of the ``total`` lower-image points)."""
    return FloorSearch(
        s.distance_m,
        CAMERA_UP,
        s.max_tilt_deg,
        s.min_camera_height_m,
        s.min_level_frac * total,
        s.iterations,
        s.seed,
    )


def _found(found: tuple[F64, float, int] | None, total: int) -> GroundPlane | None:
    """A fallback's floor (normal, offset, support) as a plane over the lower image's grid."""
    if found is None:
        return None
    normal, offset, support = found
    n = (float(normal[0]), float(normal[1]), float(normal[2]))
    return GroundPlane(n, offset, support, support / total)


def _off_walls(pts: F64, total: int, s: FloorSettings, up: F64) -> F64:
    """The points once the steep planes that dominate them are set aside: of a plane at most
    ``max_tilt_deg`` off a wall, a slab of the inlier distance cuts a band through the wall
    that can outvote a floor seen only in a strip."""
    return _walls_and_floor(pts, total, s, up)[0]


def _walls_and_floor(
    pts: F64, total: int, s: FloorSettings, up: F64
) -> tuple[F64, PlaneFit | None]:
    """:func:`_off_walls`'s points, and the floor-oriented plane its search stopped at when a
    search within ``max_tilt_deg`` on those points would fit the same (``ransac.wins_within``:
    the same seed draws the same hypotheses), else None."""
    min_cos = float(np.cos(np.radians(s.max_tilt_deg)))
    for _ in range(MAX_PLANES):
        if len(pts) < max(3, s.min_inlier_frac * total):
            break
        fit = _ransac(pts, s, up, ANY_TILT_DEG)
        if fit is None:
            break
        if float(fit.normal @ up) >= min_cos:
            same = wins_within(fit, up, s.max_tilt_deg, s.min_camera_height_m)
            return pts, fit if same else None
        pts = np.delete(pts, fit.inliers, axis=0)
    return pts, None


def _ransac(pts: F64, s: FloorSettings, up: F64, max_tilt_deg: float) -> PlaneFit | None:
    """:func:`ransac_plane` with the settings' distance, camera height, hypotheses and seed."""
    return ransac_plane(
        pts, s.distance_m, up, max_tilt_deg, s.min_camera_height_m, s.iterations, s.seed
    )


def _support(pts: F64, fit: PlaneFit, s: FloorSettings) -> int:
    """How many of ``pts`` are within the inlier distance of a fitted plane."""
    return int(np.count_nonzero(np.abs(pts @ fit.normal + fit.offset) < s.distance_m))


def _lowest(pts: F64, total: int, s: FloorSettings, plane: GroundPlane) -> GroundPlane:
    """The floor under ``plane`` when a floor's worth of points lies below it (``plane`` is then
    a desk, a seat or a table top): the lowest level parallel to it that enough points reach.

    Everything standing on a floor (legs of desks, chairs and people) reaches down to it, so
    the floor is the lowest well-supported level of the points below ``plane`` even where the
    desks hide most of it; that level's points are refitted as a plane parallel to ``plane``
    when they are a floor's worth, else the level is taken with ``plane``'s normal."""
    for _ in range(MAX_PLANES - 1):
        heights = plane.heights(pts)
        below = heights < -BELOW_SIGMAS * s.distance_m
        if np.count_nonzero(below) < max(3, s.min_inlier_frac * total):
            return plane
        level = _lowest_level(heights[below], s.distance_m, s.min_level_frac * total)
        if level is None:
            return plane
        near = pts[np.abs(heights - level) < BELOW_SIGMAS * s.distance_m]
        up = np.asarray(plane.normal, np.float64)
        lower = _fit_numpy(near, total, _parallel(s), up) if len(near) >= 3 else None
        if lower is None:
            support = int(np.count_nonzero(np.abs(heights - level) < s.distance_m))
            lower = GroundPlane(plane.normal, plane.offset - level, support, support / total)
        plane = lower
    return plane


def _lowest_level(heights: F64, bin_m: float, min_points: float) -> float | None:
    """The lowest height (of points below a plane, negative) that at least ``min_points``
    of them share within two bins of ``bin_m``, or None."""
    edges = np.arange(heights.min(), heights.max() + 2 * bin_m, bin_m)
    counts, _ = np.histogram(heights, edges)
    pairs = counts[:-1] + counts[1:] if len(counts) > 1 else counts
    supported = np.flatnonzero(pairs >= max(3.0, min_points))
    if not len(supported):
        return None
    k = int(supported[0])
    in_level = heights[(heights >= edges[k]) & (heights < edges[min(k + 2, len(edges) - 1)])]
    return float(np.median(in_level))


def _parallel(s: FloorSettings) -> FloorSettings:
    """The settings for a plane parallel to one already found."""
    return replace(s, max_tilt_deg=PARALLEL_DEG)


def _fit_open3d(frame: Frame, pts: F64, total: int, s: FloorSettings) -> GroundPlane | None:
    import open3d as o3d  # only this method needs it; importing it costs ~0.5 s a process

    o3d.utility.random.seed(s.seed)
    rejected = []
    for _ in range(MAX_PLANES):
        if len(pts) < max(3, s.min_inlier_frac * total):
            break
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        model, inliers = cloud.segment_plane(s.distance_m, 3, s.iterations)
        normal = np.asarray(model[:3], np.float64)
        norm = float(np.linalg.norm(normal))
        if norm == 0:
            break
        normal, offset = normal / norm, float(model[3]) / norm
        if offset < 0:
            normal, offset = -normal, -offset
        tilt = float(np.degrees(np.arccos(np.clip(normal @ CAMERA_UP, -1.0, 1.0))))
        fraction = len(inliers) / total
        if fraction < s.min_inlier_frac:
            break
        if tilt <= s.max_tilt_deg and offset >= s.min_camera_height_m:
            found = (float(normal[0]), float(normal[1]), float(normal[2]))
            return GroundPlane(found, offset, len(inliers), fraction)
        rejected.append(f"tilt {tilt:.0f} deg, camera {offset:.2f} m above, {100 * fraction:.0f} %")
        pts = np.delete(pts, np.asarray(inliers, np.intp), axis=0)
    log.info("frame %r: no ground plane (rejected planes: %s)", frame.frame_id, rejected or "none")
    return None


def _depth_along(frame: Frame, axis: tuple[float, ...]) -> F32:
    """Every pixel's camera point projected on ``axis`` (HxW float32, NaN without depth): its
    depth times the dot product of its ray with the axis."""
    ray_x, ray_y = frame.camera.rays
    ax, ay, az = (np.float32(v) for v in axis)
    slope = (ray_x[0] * ax)[None, :] + (ray_y[:, 0] * ay + az)[:, None]
    along: F32 = depth_of(frame) * slope
    return along
