"""HOG's scale pyramid run level by level, each level only on the rows and at the sizes where
a person standing on the ground plane can be (OpenCV's detectMultiScale when unrestricted).

A point at the camera's height projects onto the floor's horizon line whatever the pitch, so
a person standing on the floor at distance d with height H has a head row fixed by (d, H);
the window size of a level fixes d for each H. Levels whose people would all be farther than
the farthest depth in the frame (or nearer than the nearest) are skipped: the depth check
would reject whatever they find.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt
from cv2.typing import MatLike

from peoplepose.detectors import geometry as geo

WINDOW = (64, 128)
GROUP_EPS = 0.2
GROUP_THRESHOLD = 2
MAX_LEVELS = 64
HEIGHT_SAMPLES = 5
MIN_FILL, MAX_FILL = 0.5, 1.2
"""The least and most of a window's height a person standing in it fills."""
DEPTH_MARGIN = 0.1
"""The frame's depth range is widened by this share on each side."""
I64 = npt.NDArray[np.int64]
F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class StandingPrior:
    """Who can stand in the image: heights (m) and the slack of the rows (window heights)."""

    min_person_m: float
    max_person_m: float
    slack_frac: float


@dataclass(frozen=True)
class Band:
    """Rows (resized-image pixels) the window tops of one level may take, or None: skip."""

    top_lo: float
    top_hi: float


def level_scales(size: tuple[int, int], scale: float) -> list[float]:
    """The pyramid scales of detectMultiScale for an image of ``size`` (width, height)."""
    scales, s = [], 1.0
    for _ in range(MAX_LEVELS):
        if round(size[0] / s) < WINDOW[0] or round(size[1] / s) < WINDOW[1]:
            break
        scales.append(s)
        s *= scale
    return scales


def standing_bands(
    plane: geo.GroundPlane,
    fy: float,
    cy: float,
    resize: float,
    scales: list[float],
    depth_range: tuple[float, float],
    prior: StandingPrior,
) -> list[Band | None]:
    """Per pyramid level, the window-top rows (resized image) of a person standing on
    ``plane`` within ``depth_range`` (metres, widened by ``DEPTH_MARGIN``); None: nobody fits."""
    _, forward, up = plane.axes()
    heights = np.linspace(prior.min_person_m, prior.max_person_m, HEIGHT_SAMPLES)
    near = depth_range[0] / (1.0 + DEPTH_MARGIN)
    far = depth_range[1] * (1.0 + DEPTH_MARGIN)
    bands: list[Band | None] = []
    for s in scales:
        window = WINDOW[1] * s / resize  # window height in original pixels
        d_lo = np.maximum(fy * heights / (MAX_FILL * window), near)
        d_hi = np.minimum(fy * heights / (MIN_FILL * window), far)
        fits = d_lo <= d_hi
        if not fits.any():
            bands.append(None)
            continue
        h = np.concatenate([heights[fits], heights[fits]])
        dist = np.concatenate([d_lo[fits], d_hi[fits]])
        head = dist[:, None] * forward + (h - plane.offset)[:, None] * up
        head_row = cy + fy * head[:, 1] / np.maximum(head[:, 2], 1e-6)
        top = head_row - (1.0 - fy * h / (dist * window)) / 2.0 * window
        slack = prior.slack_frac * window
        bands.append(Band((top.min() - slack) * resize, (top.max() + slack) * resize))
    return bands


def similarity_labels(similar: npt.NDArray[np.bool_]) -> I64:
    """Connected-component labels of a symmetric, reflexive similarity matrix, numbered as
    scipy's ``connected_components`` numbers them (by each component's lowest index): each
    index takes the lowest index among its neighbours' until none changes (with pointer
    jumping), without scipy's sparse-graph set-up, which dominates on the few windows here."""
    count = len(similar)
    lowest = np.arange(count)
    while True:
        step = np.where(similar, lowest[None, :], count).min(axis=1)
        step = step[step]
        if np.array_equal(step, lowest):
            break
        lowest = step
    labels: I64 = np.unique(lowest, return_inverse=True)[1].astype(np.int64)
    return labels


def group_rectangles(rects: I64, weights: F64) -> tuple[I64, F64]:
    """OpenCV's HOGDescriptor::groupRectangles (eps 0.2, threshold 2): similar windows averaged,
    the best weight kept, classes of <= 2 windows dropped, small ones inside big ones dropped."""
    if len(rects) == 0:
        return np.zeros((0, 4), np.int64), np.zeros(0)
    x, y, w, h = (rects[:, i].astype(np.float64) for i in range(4))
    delta = GROUP_EPS * 0.5 * (np.minimum.outer(w, w) + np.minimum.outer(h, h))
    similar = (np.abs(np.subtract.outer(x, x)) <= delta) & (
        np.abs(np.subtract.outer(y, y)) <= delta
    )
    similar &= np.abs(np.subtract.outer(x + w, x + w)) <= delta
    similar &= np.abs(np.subtract.outer(y + h, y + h)) <= delta
    labels = similarity_labels(similar)
    n = np.bincount(labels)
    mean = np.stack([np.bincount(labels, rects[:, i]) / n for i in range(4)], 1)
    box = np.rint(mean).astype(np.int64)  # Rect_<double> to Rect rounds
    best = np.full(len(n), -np.inf)
    np.maximum.at(best, labels, weights)
    keep = []
    for i in np.flatnonzero(n > GROUP_THRESHOLD):
        inside = False
        for j in np.flatnonzero(n > GROUP_THRESHOLD):
            if i == j:
                continue
            dx, dy = round(box[j, 2] * GROUP_EPS), round(box[j, 3] * GROUP_EPS)
            if (
                box[i, 0] >= box[j, 0] - dx
                and box[i, 1] >= box[j, 1] - dy
                and box[i, 0] + box[i, 2] <= box[j, 0] + box[j, 2] + dx
                and box[i, 1] + box[i, 3] <= box[j, 1] + box[j, 3] + dy
                and (n[j] > max(3, n[i]) or n[i] < 3)
            ):
                inside = True
                break
        if not inside:
            keep.append(i)
    return box[keep].reshape(-1, 4), best[keep]


def scan(
    hog: cv2.HOGDescriptor,
    image: MatLike,
    scale: float,
    stride: int,
    hit_threshold: float,
    bands: list[Band | None] | None,
    exact: bool = True,
) -> tuple[I64, F64]:
    """HOG windows over the pyramid of ``image``, each level restricted to its band (None in
    ``bands``: level skipped; ``bands`` None: every level whole), grouped as OpenCV does.

    ``exact`` scales the levels with OpenCV's bit-exact bilinear, as detectMultiScale does;
    otherwise with the SIMD bilinear (about 4x faster; pixels differ by a grey level or so).
    """
    height, width = image.shape[:2]
    scales = level_scales((width, height), scale)
    rects: list[I64] = []
    weights: list[F64] = []
    for k, s in enumerate(scales):
        band = None if bands is None else bands[k]
        if bands is not None and band is None:
            continue
        size = (round(width / s), round(height / s))
        level = (
            image
            if size == (width, height)
            else cv2.resize(
                image, size, interpolation=cv2.INTER_LINEAR_EXACT if exact else cv2.INTER_LINEAR
            )
        )
        row0, row1 = 0, size[1]
        if band is not None:  # window tops in [lo, hi] (level rows), on the stride grid
            lo = max(0, int(np.floor(band.top_lo / s / stride)) * stride)
            hi = min(size[1] - WINDOW[1], int(np.ceil(band.top_hi / s)))
            if hi < lo:
                continue
            row0, row1 = lo, min(size[1], hi + WINDOW[1])
        found, score = hog.detect(
            level[row0:row1], hitThreshold=hit_threshold, winStride=(stride, stride), padding=(0, 0)
        )
        if len(found) == 0:
            continue
        pts = np.asarray(found, np.float64).reshape(-1, 2) + np.array([0.0, row0])
        win = [round(WINDOW[0] * s), round(WINDOW[1] * s)]
        rects.append(
            np.concatenate([np.rint(pts * s), np.tile(win, (len(pts), 1))], 1).astype(np.int64)
        )
        weights.append(np.ravel(score).astype(np.float64))
    if not rects:
        return np.zeros((0, 4), np.int64), np.zeros(0)
    return group_rectangles(np.concatenate(rects), np.concatenate(weights))
