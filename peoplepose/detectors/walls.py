"""Walls cut from ppm's polar grid, so a person standing against one stands apart from it.

A person hides the wall behind them below their head and not above it. So, in a group of
occupied cells too big for one person, the cells with points higher than anyone (or seen at
the image's top edge: a surface that goes on above the view) are a backdrop; of the group's
cells only those in front of a backdrop cell (or of the ceiling) in their angle column,
farther from it than the sensor's depth spread, stay. What stays of a cut group is a person
only with a person's shape (``profile.HeadAndShoulders``), which the detector checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo

Cells = npt.NDArray[np.bool_]
# a PrimeSense sensor's (Kinect v1, Xtion) depth spread, z^2 x (disparity step 1/8 px + two
# sigmas of its 0.063 px noise) / (focal 525 px x baseline 0.075 m): 0.16 m at 5 m
DEPTH_SPREAD_PER_M2 = (0.125 + 2 * 0.063) / (525.0 * 0.075)


@dataclass(frozen=True)
class PolarGrid:
    """A polar grid's shape and extent: rows are ranges, columns angles."""

    range_bins: int
    angle_bins: int
    min_range_m: float
    max_range_m: float
    fov_deg: float
    dilate_px: int

    @property
    def bin_m(self) -> float:
        """The depth of one range bin."""
        return (self.max_range_m - self.min_range_m) / self.range_bins

    def dilated(self, occupied: Cells) -> npt.NDArray[np.uint8]:
        """The grid of occupied flat cells, dilated by ``dilate_px`` cells."""
        grid = occupied.reshape(self.range_bins, self.angle_bins).view(np.uint8)
        if self.dilate_px > 0:
            size = 2 * self.dilate_px + 1
            grid = np.asarray(cv2.dilate(grid, np.ones((size, size), np.uint8)), np.uint8)
        return grid

    def too_big(self, stats: npt.NDArray[np.int32], width_m: float, depth_m: float) -> Cells:
        """Per component (rows of OpenCV's stats on the dilated grid): True when its box is
        wider across the view than ``width_m`` or deeper along it than ``depth_m``."""
        pad = 2 * self.dilate_px
        cols = np.maximum(stats[:, cv2.CC_STAT_WIDTH] - pad, 1)
        rows = np.maximum(stats[:, cv2.CC_STAT_HEIGHT] - pad, 1)
        far = self.min_range_m + (stats[:, cv2.CC_STAT_TOP] + rows) * self.bin_m
        across = cols * np.radians(self.fov_deg) / self.angle_bins * far
        big: Cells = (across > width_m) | (rows * self.bin_m > depth_m)
        return big

    def spread_in_range(self, cells: Cells) -> Cells:
        """Flat cells within the sensor's depth spread (``DEPTH_SPREAD_PER_M2`` x range^2)
        of the given flat cells along the range, in the same angle column."""
        rows, cols = np.divmod(np.flatnonzero(cells), self.angle_bins)
        reach = ((rows + 0.5) * self.bin_m + self.min_range_m) ** 2 * DEPTH_SPREAD_PER_M2
        steps = np.ceil(reach / self.bin_m).astype(np.intp)
        marks = np.zeros((self.range_bins + 1, self.angle_bins), np.int32)
        np.add.at(marks, (np.maximum(rows - steps, 0), cols), 1)
        np.add.at(marks, (np.minimum(rows + steps + 1, self.range_bins), cols), -1)
        spread: Cells = (np.cumsum(marks, axis=0)[:-1] > 0).reshape(-1)
        return spread


def without_walls(
    grid: PolarGrid,
    occupied: Cells,
    backdrop: npt.NDArray[np.intp],
    person_m: tuple[float, float],
    above: npt.NDArray[np.intp],
) -> tuple[Cells, Cells]:
    """The occupied flat cells without walls, and the cells of the groups cut. ``backdrop``:
    flat cells seen where no person can be (above anyone, or at the image's top edge);
    ``person_m``: the widest and thickest person box; ``above``: flat cells of points over
    the binned band (the ceiling). Only groups bigger than a person are cut: of their cells,
    those with a backdrop cell, or the ceiling, behind them in their angle column stay; the
    backdrop cells, the cells within the depth spread of them and the rest of the wall
    (nothing of it seen above a person) are dropped."""
    high = np.zeros_like(occupied)
    high[backdrop] = True
    high &= occupied
    if not high.any():
        return occupied, high
    labels, _, stats = geo.components(grid.dilated(occupied))
    flat = labels.reshape(-1)
    big = grid.too_big(stats, *person_m)
    big[0] = False
    touched = np.zeros_like(big)  # the groups with a backdrop cell
    touched[flat[high]] = True
    walls = (big & touched)[flat] & occupied
    high &= walls
    rows = np.arange(grid.range_bins)[:, None]
    behind = high.copy()
    behind[above] = True
    farthest = np.where(behind.reshape(grid.range_bins, grid.angle_bins), rows, -1).max(axis=0)
    in_front = (rows < farthest[None, :]).reshape(-1)
    kept: Cells = occupied & ~(walls & (grid.spread_in_range(high) | ~in_front))
    return kept, walls
