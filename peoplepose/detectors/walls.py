"""Walls cut from ppm's polar grid, so a person standing against one stands apart from it.

A person hides the wall behind them below their head and not above it. So, in a group of
occupied cells too big for one person, the points higher than anyone (or seen at the image's
top edge: a surface that goes on above the view) are a backdrop; in each angle column they
give the wall's range, and only the group's points in front of it by more than the sensor's
depth spread stay (point by point: a cell is 7.5 cm deep, a body's front only 0.2-0.45 m
ahead of the wall; judged by the median of a point's 3x3 sampled neighbours, whose noise is
0.42 of one reading's, so a body 6 m away, where one reading spreads 0.23 m, keeps its
front). What stays of a cut group is a person only with a person's shape
(``profile.HeadAndShoulders``), which the detector checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.stats import row_nanmedians

Cells = npt.NDArray[np.bool_]
F32 = npt.NDArray[np.float32]
# a PrimeSense sensor's (Kinect v1, Xtion) depth spread: a reading of a surface lies within
# z^2 x (half its disparity step of 1/8 px, the rounding, + three sigmas of its 0.063 px noise)
# / (focal 525 px x baseline 0.075 m) of it, Khoshelham & Elberink 2012: 0.16 m at 5 m
DEPTH_SPREAD_PER_M2 = (0.125 / 2 + 3 * 0.063) / (525.0 * 0.075)
# the median of a point's 3x3 sampled neighbours (each sample >= 2 px apart, so its noise its
# own): the rounding stays, the noise's sigma shrinks to sqrt(pi / 2 / 9) = 0.42 of one reading's
MEDIAN_SPREAD_PER_M2 = (0.125 / 2 + 3 * 0.063 * np.sqrt(np.pi / 18)) / (525.0 * 0.075)
MIN_LEAN_SPAN_M = 1.0  # the heights a wall's lean is fitted over span a person's body at least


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


def without_walls(
    grid: PolarGrid,
    occupied: Cells,
    points: tuple[npt.NDArray[np.intp], F32, F32],
    backdrop: npt.NDArray[np.bool_],
    person_m: tuple[float, float],
    above: npt.NDArray[np.intp],
    image: tuple[npt.NDArray[np.intp], tuple[int, int]] | None = None,
) -> tuple[npt.NDArray[np.bool_], Cells]:
    """Per binned point, False when it is a wall's; and the cells of the groups cut.

    ``points``: the binned points' flat cells, ranges and heights; ``backdrop``: per point,
    seen where no person can be (above anyone, or at the image's top edge); ``person_m``: the
    widest and thickest person box; ``above``: flat cells of points over the binned band
    (the ceiling). Only groups bigger than a person are cut. In each angle column the wall's
    range is the median range of its backdrop points (not the ceiling's: over a person in the
    wall's group it is at the person's range), bridged over gaps of columns without them up
    to a person's width (``bridged``), leaning with height as its points say (``wall_lean``);
    a point of the group within the sensor's depth spread of it, or behind it, is the wall's:
    a body 0.2-0.35 m deep a few cm in front of it keeps its front. With ``image`` (the
    points' flat pixels in the sampled image and its shape) a point is judged by the median
    of its 3x3 neighbours' lead over the wall against that median's spread
    (``MEDIAN_SPREAD_PER_M2``) plus the wall's change of range a column (``column_steps``: a
    grazing wall's); without it by its own lead against one reading's spread. In a column
    without a wall range, the cells in front of the ceiling stay, the rest of the wall goes.
    """
    cells, ranges, heights = points
    high = np.zeros_like(occupied)
    high[cells[backdrop]] = True
    high &= occupied
    if not high.any():
        return np.ones(len(cells), np.bool_), high
    labels, _, stats = geo.components(grid.dilated(occupied))
    flat = labels.reshape(-1)
    big = grid.too_big(stats, *person_m)
    big[0] = False
    touched = np.zeros_like(big)  # the groups with a backdrop cell
    touched[flat[high]] = True
    walls = (big & touched)[flat] & occupied
    on_wall = backdrop & walls[cells]
    wall_range = column_medians(cells[on_wall] % grid.angle_bins, ranges[on_wall], grid.angle_bins)
    wall_range = bridged(wall_range, np.radians(grid.fov_deg) / grid.angle_bins, person_m[0])
    rows = np.arange(grid.range_bins)[:, None]
    ceiling = np.zeros_like(occupied)
    ceiling[above] = True
    farthest = np.where(ceiling.reshape(grid.range_bins, grid.angle_bins), rows, -1).max(axis=0)
    in_front = (rows < farthest[None, :]).reshape(-1)
    wall_at = wall_range[cells % grid.angle_bins]
    spread = wall_at**2 * DEPTH_SPREAD_PER_M2
    ahead = wall_at - ranges
    with np.errstate(invalid="ignore"):
        ahead -= wall_lean(heights, ahead, walls[cells] & (np.abs(ahead) < spread))
        if image is None:
            before_wall = ahead > spread
        else:
            # judged only where it matters: the points of cut groups in a column with a wall
            judged = np.flatnonzero(walls[cells] & np.isfinite(wall_at))
            step = column_steps(wall_range)[cells[judged] % grid.angle_bins]
            limits = wall_at[judged] ** 2 * MEDIAN_SPREAD_PER_M2 + step
            before_wall = np.zeros(len(cells), np.bool_)
            before_wall[judged] = neighbours_ahead(ahead, limits, *image, judged)
    keep = np.where(np.isfinite(wall_at), before_wall, in_front[cells])
    keep |= ~walls[cells]
    return keep, walls


def neighbours_ahead(
    values: F32,
    limits: F32,
    pixels: npt.NDArray[np.intp],
    shape: tuple[int, int],
    judged: npt.NDArray[np.intp] | None = None,
) -> npt.NDArray[np.bool_]:
    """Per judged point (``judged``: indices into the points; all by default), True when the
    median of ``values`` over its 3x3 neighbours in the (sampled) image exceeds its ``limits``
    (one per judged point): more than half of its neighbours with a value do (``pixels``: the
    points' flat indices in an image of ``shape``; NaN ones left out)."""
    h, w = shape
    padded = np.full((h + 2, w + 2), np.nan, np.float32)
    padded[pixels // w + 1, pixels % w + 1] = values
    at = pixels if judged is None else pixels[judged]
    rows, cols = at // w + 1, at % w + 1
    above = np.zeros(len(at), np.int8)
    valid = np.zeros(len(at), np.int8)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            near = padded[rows + dr, cols + dc]
            above += near > limits
            valid += np.isfinite(near)
    out: npt.NDArray[np.bool_] = 2 * above > valid
    return out


def bridged(wall_range: F32, column_rad: float, width_m: float) -> F32:
    """The wall's range with gaps of columns without backdrop readings (dropouts along the top
    row, a head in front of it) interpolated between the columns either side, where the gap
    is at most ``width_m`` (a person's) wide at that range: a flat wall goes on behind it."""
    known = np.flatnonzero(np.isfinite(wall_range))
    if len(known) < 2:
        return wall_range
    out = wall_range.copy()
    gaps = np.flatnonzero(np.diff(known) > 1)
    for left, right in zip(known[gaps], known[gaps + 1], strict=True):
        near = float(min(wall_range[left], wall_range[right]))
        if (right - left) * column_rad * near <= width_m:
            between = np.arange(left + 1, right)
            out[between] = np.interp(between, (left, right), wall_range[[left, right]])
    return out


def column_steps(wall_range: F32, window: int = 7) -> F32:
    """Per angle column, how much the wall's range changes a column: the median change over
    ``window`` columns around it (robust to a column's rounding; 0 where unknown). A point's
    neighbours span about a column each side, and at a grazing angle (a corridor's side wall)
    the range changes by ~0.1 m a column."""
    half = window // 2
    padded = np.r_[np.full(half + 1, np.nan), wall_range, np.full(half + 1, np.nan)]
    centred = (padded[2:] - padded[:-2]) / 2  # the change a column, centred on each column
    near = np.lib.stride_tricks.sliding_window_view(centred.astype(np.float32), window)
    step = np.abs(row_nanmedians(near))  # NaN: a column without neighbouring walls
    out: F32 = np.nan_to_num(step, nan=0.0).astype(np.float32)
    return out


def column_medians(columns: npt.NDArray[np.intp], values: F32, count: int) -> F32:
    """The median of ``values`` in each of ``count`` columns (NaN in a column without any)."""
    out = np.full(count, np.nan, np.float32)
    if len(columns) == 0:
        return out
    order = np.lexsort((values, columns))
    sizes = np.bincount(columns, minlength=count)
    starts = np.cumsum(sizes) - sizes
    filled = np.flatnonzero(sizes)
    out[filled] = values[order][starts[filled] + sizes[filled] // 2]
    return out


def wall_lean(heights: F32, ahead: F32, on_wall: npt.NDArray[np.bool_]) -> F32:
    """How far a wall stands ahead of its range measured above anyone, at each height: a line
    fitted to its points (``on_wall``: those near it) over height. A vertical wall's range
    changes with height when the floor under the map is tilted (a floor fitted a few degrees
    off moves it ~5 cm a metre); none fitted on less than a person's height of wall."""
    x, y = heights[on_wall].astype(np.float64), ahead[on_wall].astype(np.float64)
    if len(x) < 2 or float(np.ptp(x)) < MIN_LEAN_SPAN_M:
        return np.zeros_like(heights)
    x_mean, y_mean = float(x.mean()), float(y.mean())
    x -= x_mean
    slope = float(np.sum(x * (y - y_mean)) / np.sum(x * x))  # least squares, without BLAS
    return np.asarray(y_mean + slope * (heights - x_mean), np.float32)
