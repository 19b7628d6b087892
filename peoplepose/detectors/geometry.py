"""Per-frame geometry shared by the detectors, cached in ``frame.cache``.

Reprojection (full or sub-sampled), the depth-Canny non-edge area and its flood fill, the
RANSAC ground plane, connected components and Euclidean clustering of points.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from peoplepose.detectors.ransac import ransac_plane
from peoplepose.frame import Frame

log = logging.getLogger(__name__)

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
Mask = npt.NDArray[np.bool_]
I32 = npt.NDArray[np.int32]

CAMERA_UP = np.array([0.0, -1.0, 0.0])
MAX_PLANES = 3


def depth_of(frame: Frame) -> F32:
    """The frame's depth (metres, NaN = none); a frame without depth is a caller's error."""
    if frame.depth is None:
        msg = f"frame {frame.frame_id!r} has no depth"
        raise ValueError(msg)
    return frame.depth


def sampled_points(frame: Frame, step: int = 1) -> F32:
    """Camera-frame points of every ``step``-th pixel, (H/step)x(W/step)x3 float32; cached."""
    if step == 1:
        return frame.points()
    key = f"points/{step}"
    cached = frame.cache.get(key)
    if cached is None:
        full = frame.cache.get("points")
        if isinstance(full, np.ndarray):
            cached = full[::step, ::step]
        else:
            depth = depth_of(frame)[::step, ::step]
            ray_x, ray_y = frame.camera.rays
            cached = np.stack(
                [ray_x[::step, ::step] * depth, ray_y[::step, ::step] * depth, depth], -1
            )
        frame.cache[key] = cached
    assert isinstance(cached, np.ndarray)
    return cached


def pixels_to_points(frame: Frame, xs: npt.ArrayLike, ys: npt.ArrayLike) -> F64:
    """Reproject pixel columns ``xs`` and rows ``ys`` to (N, 3) camera points (NaN: no depth)."""
    x = np.asarray(xs, dtype=np.intp)
    y = np.asarray(ys, dtype=np.intp)
    z = depth_of(frame)[y, x].astype(np.float64)
    cam = frame.camera
    return np.stack([(x - cam.cx) / cam.fx * z, (y - cam.cy) / cam.fy * z, z], axis=-1)


def points_to_pixels(frame: Frame, points: npt.ArrayLike) -> npt.NDArray[np.intp]:
    """Camera points (N, 3) to integer pixel (x, y), (N, 2), clipped to the image."""
    uv = np.rint(frame.camera.project(points)).astype(np.intp)
    uv[:, 0] = np.clip(uv[:, 0], 0, frame.camera.width - 1)
    uv[:, 1] = np.clip(uv[:, 1], 0, frame.camera.height - 1)
    return uv


def depth_canny(frame: Frame, low: float = 30.0, high: float = 90.0) -> npt.NDArray[np.uint8]:
    """The non-edge area of the depth (uint8 0/255): depth scaled to 8 bits over its range,
    Canny, no-depth pixels as barriers, then eroded by 3x3; cached per thresholds."""
    key = f"depth_canny/{low:g}/{high:g}"
    cached = frame.cache.get(key)
    if cached is None:
        depth = depth_of(frame)
        valid = depth == depth  # not NaN
        valid8 = valid.view(np.uint8)
        filled = np.where(valid, depth, np.float32(0.0))
        lo, hi, _, _ = cv2.minMaxLoc(filled, valid8)
        scale = 255.0 / max(hi - lo, 1e-6)
        # (depth - lo) * scale truncated to 8 bits (rounding after -0.5), 0 without depth
        d8 = cv2.convertScaleAbs(filled, alpha=scale, beta=-lo * scale - 0.5)
        d8[~valid] = 0
        edges = cv2.Canny(d8, low, high)
        free = cv2.bitwise_and(valid8 * np.uint8(255), cv2.bitwise_not(edges))
        cached = cv2.erode(free, np.ones((3, 3), np.uint8))
        frame.cache[key] = cached
    assert isinstance(cached, np.ndarray)
    return cached


def _free_components(frame: Frame, low: float, high: float) -> I32:
    key = f"depth_canny_labels/{low:g}/{high:g}"
    cached = frame.cache.get(key)
    if cached is None:
        _, cached = cv2.connectedComponents(depth_canny(frame, low, high), connectivity=4)
        frame.cache[key] = cached
    assert isinstance(cached, np.ndarray)
    return cached


def flood_fill(
    frame: Frame,
    seed_xy: tuple[int, int],
    low: float = 30.0,
    high: float = 90.0,
    search_px: int = 3,
) -> Mask | None:
    """The user mask grown from a seed pixel in the depth-Canny non-edge area.

    A seed on an edge moves to the nearest non-edge pixel within ``search_px``; None when none.
    """
    labels = _free_components(frame, low, high)
    h, w = labels.shape
    x, y = int(np.clip(seed_xy[0], 0, w - 1)), int(np.clip(seed_xy[1], 0, h - 1))
    x0, x1 = max(x - search_px, 0), min(x + search_px + 1, w)
    y0, y1 = max(y - search_px, 0), min(y + search_px + 1, h)
    window = labels[y0:y1, x0:x1]
    ys, xs = np.nonzero(window)
    if len(ys) == 0:
        return None
    nearest = int(np.argmin((ys + y0 - y) ** 2 + (xs + x0 - x) ** 2))
    mask: Mask = labels == window[ys[nearest], xs[nearest]]
    return mask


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

    @classmethod
    def camera_axes(cls, camera_height_m: float) -> GroundPlane:
        """The fallback when no floor is seen: up = -y of the camera, floor at the given height."""
        return cls((0.0, -1.0, 0.0), camera_height_m, 0, 0.0, found=False)

    def heights(self, points: npt.ArrayLike) -> F64:
        """Heights above the floor of points (..., 3)."""
        heights: F64 = np.asarray(points, np.float64) @ np.asarray(self.normal) + self.offset
        return heights

    def height_image(self, frame: Frame) -> F32:
        """Height above the floor of every pixel (HxW float32, NaN without depth)."""
        ray_x, ray_y = frame.camera.rays
        nx, ny, nz = (np.float32(v) for v in self.normal)
        slope = (ray_x[0] * nx)[None, :] + (ray_y[:, 0] * ny + nz)[:, None]
        heights: F32 = depth_of(frame) * slope
        heights += np.float32(self.offset)
        return heights

    def axes(self) -> tuple[F64, F64, F64]:
        """(right, forward, up) unit vectors of the floor frame in camera coordinates."""
        up = np.asarray(self.normal, np.float64)
        forward = np.array([0.0, 0.0, 1.0]) - up[2] * up
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, up)
        return right, forward, up


def ground_plane(
    frame: Frame,
    distance_m: float = 0.05,
    lower_frac: float = 0.5,
    step: int = 8,
    max_tilt_deg: float = 30.0,
    min_camera_height_m: float = 0.2,
    min_inlier_frac: float = 0.05,
    iterations: int = 200,
    seed: int = 0,
    method: str = "numpy",
) -> GroundPlane | None:
    """RANSAC floor on the lower part of the image; cached.

    Fitted on every ``step``-th pixel of the rows below ``lower_frac`` of the height, with a
    fixed RANSAC seed (reproducible). Accepted only when its normal is within ``max_tilt_deg``
    of the camera's up and the camera is at least ``min_camera_height_m`` above it; the
    inlier fraction is over the pixels of that lower part. None (logged) when no floor is seen.

    ``method="numpy"`` (default) is :func:`ransac.ransac_plane`: it tests the orientation of
    each hypothesis before scoring it (so a wall never wins), exits early and refines by least
    squares, about 1 ms a frame. ``method="open3d"`` is the issue's Open3D ``segment_plane``
    (``iterations`` always run, then walls removed and refitted), several times slower.
    """
    key = (
        f"ground_plane/{distance_m:g}/{lower_frac:g}/{step}/{max_tilt_deg:g}/"
        f"{min_camera_height_m:g}/{min_inlier_frac:g}/{iterations}/{seed}/{method}"
    )
    if key in frame.cache:
        cached = frame.cache[key]
        assert cached is None or isinstance(cached, GroundPlane)
        return cached
    pts, total = _lower_points(frame, lower_frac, step)
    if len(pts) < max(3, min_inlier_frac * total):
        log.info(
            "frame %r: no ground plane (%d points in the lower image)", frame.frame_id, len(pts)
        )
        plane = None
    elif method == "open3d":
        plane = _fit_open3d(
            frame,
            pts,
            total,
            distance_m,
            max_tilt_deg,
            min_camera_height_m,
            min_inlier_frac,
            iterations,
            seed,
        )
    else:
        fit = ransac_plane(
            pts, distance_m, CAMERA_UP, max_tilt_deg, min_camera_height_m, iterations, seed
        )
        fraction = 0.0 if fit is None else len(fit.inliers) / total
        plane = None
        if fit is not None and fraction >= min_inlier_frac:
            normal = (float(fit.normal[0]), float(fit.normal[1]), float(fit.normal[2]))
            plane = GroundPlane(normal, fit.offset, len(fit.inliers), fraction)
        else:
            log.info(
                "frame %r: no ground plane (best floor %.0f %%)", frame.frame_id, 100 * fraction
            )
    frame.cache[key] = plane
    return plane


def _lower_points(frame: Frame, lower_frac: float, step: int) -> tuple[F64, int]:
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


def _fit_open3d(
    frame: Frame,
    pts: F64,
    total: int,
    distance_m: float,
    max_tilt_deg: float,
    min_camera_height_m: float,
    min_inlier_frac: float,
    iterations: int,
    seed: int,
) -> GroundPlane | None:
    import open3d as o3d  # only this method needs it; importing it costs ~0.5 s a process

    o3d.utility.random.seed(seed)
    rejected = []
    for _ in range(MAX_PLANES):
        if len(pts) < max(3, min_inlier_frac * total):
            break
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        model, inliers = cloud.segment_plane(distance_m, 3, iterations)
        normal = np.asarray(model[:3], np.float64)
        norm = float(np.linalg.norm(normal))
        if norm == 0:
            break
        normal, offset = normal / norm, float(model[3]) / norm
        if offset < 0:
            normal, offset = -normal, -offset
        tilt = float(np.degrees(np.arccos(np.clip(normal @ CAMERA_UP, -1.0, 1.0))))
        fraction = len(inliers) / total
        if fraction < min_inlier_frac:
            break
        if tilt <= max_tilt_deg and offset >= min_camera_height_m:
            found = (float(normal[0]), float(normal[1]), float(normal[2]))
            return GroundPlane(found, offset, len(inliers), fraction)
        rejected.append(f"tilt {tilt:.0f} deg, camera {offset:.2f} m above, {100 * fraction:.0f} %")
        pts = np.delete(pts, np.asarray(inliers, np.intp), axis=0)
    log.info("frame %r: no ground plane (rejected planes: %s)", frame.frame_id, rejected or "none")
    return None


def components(
    mask: npt.NDArray[np.uint8] | Mask, min_px: int = 1, connectivity: int = 8
) -> tuple[I32, list[int], I32]:
    """Connected components of a binary image: (labels, kept ids with >= min_px pixels, stats).

    ``stats`` rows are OpenCV's (x, y, w, h, area) per label.
    """
    image = np.asarray(mask, np.uint8)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(image, connectivity=connectivity)
    kept = [int(i) for i in np.flatnonzero(stats[:, cv2.CC_STAT_AREA] >= min_px) if i != 0]
    return np.asarray(labels, np.int32), kept, np.asarray(stats, np.int32)


def euclidean_clusters(points: npt.ArrayLike, tolerance_m: float = 0.10) -> npt.NDArray[np.intp]:
    """Cluster ids (N,) of points (N, 3): two points closer than ``tolerance_m`` share a cluster."""
    pts = np.asarray(points, np.float64)
    if len(pts) == 0:
        return np.zeros(0, np.intp)
    pairs = cKDTree(pts).query_pairs(tolerance_m, output_type="ndarray")
    graph = coo_matrix(
        (np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts))
    )
    _, labels = connected_components(graph, directed=False)
    return np.asarray(labels, np.intp)


def box_dims(points: npt.ArrayLike, plane: GroundPlane, trim: float = 1.0) -> tuple[F64, float]:
    """(width, height, thickness) in metres of points (N, 3) in the floor frame, and their top.

    Width runs along the floor's right axis, thickness along its forward axis, height along
    up; ``trim`` percent of the points is ignored at each end (flying pixels). The top is the
    highest point above the floor (``plane.heights``).
    """
    pts = np.asarray(points, np.float64)
    right, forward, up = plane.axes()
    local = pts @ np.stack([right, up, forward], 1)
    lo, hi = np.percentile(local, [trim, 100.0 - trim], axis=0)
    top = float(hi[1] + plane.offset)
    return hi - lo, top
