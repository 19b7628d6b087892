"""Where the face cascade need look: per band of face sizes, the image part whose depth (and
height above the floor) allows a face of that size."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.frame import Frame

FACE_MIN_M = 0.13  # face box side, metres: smallest and largest the cascade reports
FACE_MAX_M = 0.24
FACE_LOW_M = 0.8  # face centre above the floor: lowest and highest
FACE_HIGH_M = 2.1
GRID_PX = 8


@dataclass(frozen=True)
class Band:
    """Face sides ``[min_px, max_px]`` of the full image searched in ``(x0, y0, x1, y1)``."""

    min_px: float
    max_px: float
    roi: tuple[int, int, int, int]


def face_bands(frame: Frame, sizes: list[tuple[float, float]]) -> list[Band]:
    """A band per ``(min_px, max_px)`` face size range whose region is not empty."""
    depth = geo.depth_of(frame)[::GRID_PX, ::GRID_PX]
    h, w = frame.shape
    plausible = np.isfinite(depth)
    plane = geo.ground_plane(frame)
    if plane is not None:
        ray_x, ray_y = frame.camera.rays
        points = np.stack(
            [ray_x[::GRID_PX, ::GRID_PX] * depth, ray_y[::GRID_PX, ::GRID_PX] * depth, depth], -1
        )
        heights = plane.heights(points)
        with np.errstate(invalid="ignore"):
            plausible &= (heights >= FACE_LOW_M) & (heights <= FACE_HIGH_M)
    bands = []
    for min_px, max_px in sizes:
        with np.errstate(invalid="ignore"):
            near, far = frame.camera.fx * FACE_MIN_M / max_px, frame.camera.fx * FACE_MAX_M / min_px
            cells = plausible & (depth >= near) & (depth <= far)
        rows, cols = np.flatnonzero(cells.any(axis=1)), np.flatnonzero(cells.any(axis=0))
        if len(rows) == 0:
            continue
        pad = int(min(max_px, 2 * min_px)) + GRID_PX
        x0, x1 = max(0, cols[0] * GRID_PX - pad), min(w, (cols[-1] + 1) * GRID_PX + pad)
        y0, y1 = max(0, rows[0] * GRID_PX - pad), min(h, (rows[-1] + 1) * GRID_PX + pad)
        bands.append(Band(min_px, max_px, (int(x0), int(y0), int(x1), int(y1))))
    return bands
