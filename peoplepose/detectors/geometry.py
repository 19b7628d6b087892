"""Per-frame geometry shared by the detectors, cached in the frame's :class:`FrameCache`.

Reprojection (full or sub-sampled), the depth-Canny non-edge area and its flood fill,
connected components and Euclidean clustering of points; the ground plane is
:mod:`peoplepose.detectors.ground`'s (re-exported here).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from peoplepose.detectors.cache import cache_of
from peoplepose.detectors.ground import GroundPlane, depth_of, ground_plane
from peoplepose.detectors.stats import column_percentiles
from peoplepose.frame import Frame

__all__ = [
    "GroundPlane",
    "box_dims",
    "components",
    "depth_canny",
    "depth_of",
    "euclidean_clusters",
    "flood_fill",
    "ground_plane",
    "index_pixels",
    "mask_indices",
    "mask_pixels",
    "pixels_to_points",
    "points_to_pixels",
    "sampled_points",
]

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
Mask = npt.NDArray[np.bool_]
I32 = npt.NDArray[np.int32]


def sampled_points(frame: Frame, step: int = 1) -> F32:
    """Camera-frame points of every ``step``-th pixel, (H/step)x(W/step)x3 float32; cached."""
    if step == 1:
        return frame.points()
    points = cache_of(frame).points
    cached = points.get(step)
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
        points[step] = cached
    return cached


def pixels_to_points(frame: Frame, xs: npt.ArrayLike, ys: npt.ArrayLike) -> F64:
    """Reproject pixel columns ``xs`` and rows ``ys`` (inside the image) to (N, 3) camera points
    (NaN: no depth); the depths are taken by flat index, a few times faster than by row and
    column."""
    x = np.asarray(xs, dtype=np.intp)
    y = np.asarray(ys, dtype=np.intp)
    depth = depth_of(frame)
    z = depth.take(y * depth.shape[1] + x).astype(np.float64)
    cam = frame.camera
    points = np.empty((len(z), 3))
    for column, (pixel, centre, focal) in enumerate(((x, cam.cx, cam.fx), (y, cam.cy, cam.fy))):
        ray = np.subtract(pixel, centre)  # the same operations, in place on one temporary
        np.divide(ray, focal, out=ray)
        np.multiply(ray, z, out=points[:, column])
    points[:, 2] = z
    return points


def points_to_pixels(frame: Frame, points: npt.ArrayLike) -> npt.NDArray[np.intp]:
    """Camera points (N, 3) to integer pixel (x, y), (N, 2), clipped to the image."""
    uv = np.rint(frame.camera.project(points)).astype(np.intp)
    uv[:, 0] = np.clip(uv[:, 0], 0, frame.camera.width - 1)
    uv[:, 1] = np.clip(uv[:, 1], 0, frame.camera.height - 1)
    return uv


def mask_indices(mask: npt.NDArray[np.generic]) -> npt.NDArray[np.intp]:
    """Flat indices of a mask's non-zero pixels, in raster order (``np.flatnonzero``, on a
    boolean view: a few times faster than ``np.nonzero`` of the 2-D mask)."""
    return np.flatnonzero(mask if mask.dtype == np.bool_ else mask != 0)


def index_pixels(
    flat: npt.NDArray[np.intp], width: int
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Rows and columns of flat pixel indices in an image ``width`` pixels wide."""
    rows = flat // width
    return rows, flat - rows * width


def mask_pixels(mask: npt.NDArray[np.generic]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Rows and columns of a 2-D mask's non-zero pixels in raster order: ``np.nonzero(mask)``."""
    return index_pixels(mask_indices(mask), mask.shape[1])


def depth_canny(frame: Frame, low: float = 30.0, high: float = 90.0) -> npt.NDArray[np.uint8]:
    """The non-edge area of the depth (uint8 0/255): depth scaled to 8 bits over its range,
    Canny, no-depth pixels as barriers, then eroded by 3x3; cached per thresholds."""
    free = cache_of(frame).free
    cached = free.get((low, high))
    if cached is None:
        depth = depth_of(frame)
        valid255 = cv2.compare(depth, depth, cv2.CMP_EQ)  # 255 where not NaN, else 0
        filled = np.array(depth, np.float32, order="C")  # NaN as 0: np.where's, 4x faster
        cv2.patchNaNs(filled, 0.0)
        lo, hi, _, _ = cv2.minMaxLoc(filled, valid255)
        scale = 255.0 / max(hi - lo, 1e-6)
        # (depth - lo) * scale truncated to 8 bits (rounding after -0.5), 0 without depth
        d8 = cv2.convertScaleAbs(filled, alpha=scale, beta=-lo * scale - 0.5)
        d8 = cv2.bitwise_and(d8, valid255)
        edges = cv2.Canny(d8, low, high)
        area = cv2.bitwise_and(valid255, cv2.bitwise_not(edges))
        cached = np.asarray(cv2.erode(area, np.ones((3, 3), np.uint8)), np.uint8)
        free[(low, high)] = cached
    return cached


def _free_components(frame: Frame, low: float, high: float) -> I32:
    labels = cache_of(frame).free_labels
    cached = labels.get((low, high))
    if cached is None:
        _, found = cv2.connectedComponents(depth_canny(frame, low, high), connectivity=4)
        cached = np.asarray(found, np.int32)
        labels[(low, high)] = cached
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


def components(
    mask: npt.NDArray[np.uint8] | Mask, min_px: int = 1, connectivity: int = 8
) -> tuple[I32, list[int], I32]:
    """Connected components of a binary image: (labels, kept ids with >= min_px pixels, stats).

    ``stats`` rows are OpenCV's (x, y, w, h, area) per label. 8-connected components are
    labelled by BBDT (Grana): the labels of OpenCV's default Spaghetti, which scans the same
    2x2 blocks in the same order, at about half its time on these small images.
    """
    image = np.asarray(mask, np.uint8)
    if connectivity == 8:
        _, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
            image, 8, cv2.CV_32S, cv2.CCL_GRANA
        )
    else:
        _, labels, stats, _ = cv2.connectedComponentsWithStats(image, connectivity=connectivity)
    kept = [int(i) for i in np.flatnonzero(stats[:, cv2.CC_STAT_AREA] >= min_px) if i != 0]
    return np.asarray(labels, np.int32), kept, np.asarray(stats, np.int32)


def kept_components(
    mask: npt.NDArray[np.uint8] | Mask, min_px: int = 1
) -> tuple[I32, list[int], I32]:
    """``components(mask, min_px)`` (8-connected) with the stats of the kept labels only: the
    same labels and kept ids, their stats rows OpenCV's, every other row zeros. OpenCV's
    stats pass costs several times its labelling on these images; here each label's box
    comes from ``scipy.ndimage.find_objects`` (one pass over the labels) and only a label
    whose box holds ``min_px`` pixels has its pixels counted, within its box."""
    count, labels = _labels_8(mask)
    stats = np.zeros((count, 5), np.int32)
    kept = []
    for label, (rows, cols) in enumerate(ndimage.find_objects(labels, count - 1), 1):
        w, h = cols.stop - cols.start, rows.stop - rows.start
        if w * h < min_px:
            continue
        area = int(np.count_nonzero(labels[rows, cols] == label))
        if area >= min_px:
            stats[label] = cols.start, rows.start, w, h, area
            kept.append(label)
    return labels, kept, stats


def labelled(mask: npt.NDArray[np.uint8] | Mask) -> tuple[I32, list[int]]:
    """``components(mask)``'s labels and ids (8-connected, every label), without its stats."""
    count, labels = _labels_8(mask)
    return labels, list(range(1, count))


def _labels_8(mask: npt.NDArray[np.uint8] | Mask) -> tuple[int, I32]:
    """The label count (background included) and the 8-connected labels by BBDT (Grana)."""
    image = mask.view(np.uint8) if mask.dtype == np.bool_ else np.asarray(mask, np.uint8)
    count, found = cv2.connectedComponentsWithAlgorithm(image, 8, cv2.CV_32S, cv2.CCL_GRANA)
    return int(count), np.asarray(found, np.int32)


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
    lo, hi = column_percentiles(local, (trim, 100.0 - trim))
    top = float(hi[1] + plane.offset)
    return hi - lo, top
