"""ppm's polar map: the cell (range, angle on the floor) each sampled pixel's point falls in.

A pixel's ray has fixed floor-frame coordinates per metre of depth (``axis_coefficients``), so
its angle on the floor and its range per metre of depth depend only on the camera and the
floor's direction: :class:`PolarCells` computes them once while the floor stays the same (a
floor carried over a recording's frames) and scales them by each frame's depth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.ground import GroundPlane
from peoplepose.detectors.walls import PolarGrid
from peoplepose.frame import CameraModel, Frame

F32 = npt.NDArray[np.float32]
Coefficients = tuple[F32, F32, F32]
Binned = tuple[npt.NDArray[np.intp], npt.NDArray[np.intp], F32, F32]


def axis_coefficients(frame: Frame, plane: GroundPlane, step: int) -> Coefficients:
    """Per sampled pixel (H/step x W/step each): its floor-frame right, up and forward
    coordinates at depth 1 (separable in rows and columns, so built by broadcasting)."""
    ray_x, ray_y = frame.camera.rays
    u = ray_x[0, ::step].astype(np.float64)
    v = ray_y[::step, 0].astype(np.float64)
    right, forward, up = plane.axes()
    grids = [
        (u * axis[0])[None, :].astype(np.float32)
        + (v * axis[1] + axis[2])[:, None].astype(np.float32)
        for axis in (right, up, forward)
    ]
    return grids[0], grids[1], grids[2]


@dataclass(frozen=True)
class Rays:
    """What a floor tells of the sampled pixels' rays: their floor-frame coefficients, their
    angle bins (fractional), their range per metre of depth and whether they are in the fov."""

    coefficients: Coefficients
    angle: F32
    radial: F32
    in_fov: npt.NDArray[np.bool_]


class PolarCells:
    """The polar grid's cells of sampled pixels, with the rays of the last floor kept."""

    def __init__(self, grid: PolarGrid) -> None:
        self.grid = grid
        self._last: tuple[tuple[CameraModel, tuple[float, float, float], int], Rays] | None = None

    def rays(self, frame: Frame, plane: GroundPlane, step: int) -> Rays:
        """The rays of every ``step``-th pixel over ``plane`` (kept while camera and floor's
        direction stay; read-only arrays)."""
        key = (frame.camera, plane.normal, step)
        if self._last is None or self._last[0] != key:
            coeff = axis_coefficients(frame, plane, step)
            side, _, ahead = coeff
            half = np.float32(np.radians(self.grid.fov_deg) / 2)
            angle = (np.arctan2(side, ahead) + half) * np.float32(self.grid.angle_bins / (2 * half))
            radial = np.sqrt(side * side + ahead * ahead)
            in_fov = (angle >= 0) & (angle < self.grid.angle_bins)
            for array in (*coeff, angle, radial, in_fov):
                array.setflags(write=False)
            self._last = (key, Rays(coeff, angle, radial, in_fov))
        return self._last[1]

    def cells(self, z: F32, rays: Rays, offset: float) -> Binned:
        """Flat indices of the sampled pixels (depth ``z``) inside the polar grid, their flat
        cells, their heights above the floor (``offset``: camera height) and their ranges on it."""
        span = self.grid.max_range_m - self.grid.min_range_m + 1e-9
        ranges = z * rays.radial
        ri = ranges - np.float32(self.grid.min_range_m)
        ri *= np.float32(self.grid.range_bins / span)
        height = z * rays.coefficients[1]
        height += np.float32(offset)
        inside = rays.in_fov & (ri >= 0) & (ri < self.grid.range_bins)
        inside &= np.isfinite(height)
        pixels = np.flatnonzero(inside)
        cells = ri.reshape(-1)[pixels].astype(np.intp) * self.grid.angle_bins
        cells += rays.angle.reshape(-1)[pixels].astype(np.intp)
        return pixels, cells, height.reshape(-1)[pixels], ranges.reshape(-1)[pixels]
