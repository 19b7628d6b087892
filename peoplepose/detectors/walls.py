"""Walls cut from ppm's polar grid, so a person standing against one stands apart from it.

A person hides the wall behind them below their head and not above it. So, in a group of
occupied cells too big for one person, the points higher than anyone (or seen at the image's
top edge: a surface that goes on above the view) are a backdrop; in each angle column they
give the wall's range, and only the group's points in front of it by more than the sensor's
depth spread stay (point by point: a cell is 7.5 cm deep, a body's front only 0.2-0.45 m
ahead of the wall; judged by its 3x3 sampled neighbours: most of them, and their mean, ahead
by three sigmas of that mean's and the wall's estimate's noise, where the noise dithers the
sensor's rounding away, so a body 6 m away, where one reading spreads 0.23 m, keeps its
front and its head). What stays of a cut group is a person only with a person's shape
(``profile.HeadAndShoulders``), which the detector checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.stats import column_counts, row_nanmedians

Cells = npt.NDArray[np.bool_]
F32 = npt.NDArray[np.float32]
# a PrimeSense sensor's (Kinect v1, Xtion) depth spread: a reading of a surface lies within
# z^2 x (half its disparity step of 1/8 px, the rounding, + three sigmas of its 0.063 px noise)
# / (focal 525 px x baseline 0.075 m) of it, Khoshelham & Elberink 2012: 0.16 m at 5 m
DEPTH_SPREAD_PER_M2 = (0.125 / 2 + 3 * 0.063) / (525.0 * 0.075)
# one reading's sigma, noise and rounding together: a noise of half a step's sigma dithers the
# 1/8 px rounding, so the mean of n readings (samples >= 2 px apart, each its own noise) has
# sigma sqrt(0.063^2 + 0.125^2 / 12) / sqrt(n) px and no bias, where a median keeps the rounding
READING_SIGMA_PER_M2 = float(np.hypot(0.063, 0.125 / np.sqrt(12.0))) / (525.0 * 0.075)
LEAD_SIGMAS = 3.0  # a point is ahead of the wall by three sigmas of its neighbours' lead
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
    image: tuple[npt.NDArray[np.intp], tuple[int, int]],
    tall: npt.NDArray[np.bool_],
) -> tuple[npt.NDArray[np.bool_], Cells]:
    """Per binned point, False when it is a wall's; and the cells of the groups cut.

    ``points``: the binned points' flat cells, ranges and heights; ``backdrop``: per point,
    seen where no person can be (above anyone, or at the image's top edge); ``person_m``: the
    widest and thickest person box; ``above``: flat cells of points over the binned band
    (the ceiling). Only groups bigger than a person are cut. In each angle column the wall's
    range is the mean range of its backdrop points near their median (``column_means``; not
    the ceiling's: over a person in the wall's group it is at the person's range), averaged
    over the columns either side (``smoothed``); ``tall``: per point, a backdrop higher than
    anyone (the rest is seen at the image's top edge, which may cut a body standing before
    the wall): a run of columns without such points that stands nearer than the wall
    either side is left out (``without_bodies``); bridged over gaps of columns without them up
    to a person's width (``bridged``), leaning with height as its points say (``wall_lean``);
    a point of the group within the sensor's depth spread of it, or behind it, is the wall's:
    a body 0.2-0.35 m deep a few cm in front of it keeps its front. ``image``: the points'
    flat pixels in the sampled image and its shape; a point is judged by its 3x3 neighbours'
    leads over the wall (``neighbours_lead``): most of them, and their mean, ahead by
    ``LEAD_SIGMAS`` sigmas of that mean's and the wall estimate's noise
    (``READING_SIGMA_PER_M2``) plus the wall's change of range a column (``column_steps``: a
    grazing wall's). In a column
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
    if not walls.any():  # no group to cut: every point stays, as below
        return np.ones(len(cells), np.bool_), walls
    in_walls = walls[cells]  # per point: in a cut group
    point_columns = cells % grid.angle_bins
    on_wall = backdrop & in_walls
    columns = point_columns[on_wall]
    medians = column_medians(columns, ranges[on_wall], grid.angle_bins)
    wall_range, wall_n = column_means(columns, ranges[on_wall], medians)
    column_rad = np.radians(grid.fov_deg) / grid.angle_bins
    sure = np.bincount(columns[tall[on_wall]], minlength=grid.angle_bins) > 0
    wall_range = without_bodies(wall_range, sure, column_rad, person_m[0])
    wall_n[np.isnan(wall_range)] = np.nan
    wall_range, wall_n = smoothed(wall_range, wall_n)
    wall_range = bridged(wall_range, column_rad, person_m[0])
    known = np.flatnonzero(np.isfinite(wall_n))
    if len(known):  # a bridged column's readings: those either side, interpolated
        wall_n = np.interp(np.arange(len(wall_n)), known, wall_n[known]).astype(np.float32)
    rows = np.arange(grid.range_bins)[:, None]
    ceiling = np.zeros_like(occupied)
    ceiling[above] = True
    farthest = np.where(ceiling.reshape(grid.range_bins, grid.angle_bins), rows, -1).max(axis=0)
    in_front = (rows < farthest[None, :]).reshape(-1)
    wall_at = wall_range[point_columns]
    spread = wall_at**2 * DEPTH_SPREAD_PER_M2
    ahead = wall_at - ranges
    with np.errstate(invalid="ignore"):
        ahead -= wall_lean(heights, ahead, in_walls & (np.abs(ahead) < spread))
        # judged only where it matters: the points of cut groups in a column with a wall
        judged = np.flatnonzero(in_walls & np.isfinite(wall_at))
        column = point_columns[judged]
        near = neighbours_lead(ahead, *image, judged)
        count = column_counts(np.isfinite(near))
        noise = np.sqrt(1 / np.maximum(count, 1) + 1 / wall_n[column])
        limits = LEAD_SIGMAS * wall_at[judged] ** 2 * READING_SIGMA_PER_M2 * noise
        limits += column_steps(wall_range)[column]
        before_wall = np.zeros(len(cells), np.bool_)
        before_wall[judged] = leading(near, limits, count)
    keep = np.where(np.isfinite(wall_at), before_wall, in_front[cells])
    keep |= ~in_walls
    return keep, walls


def neighbours_lead(
    values: F32,
    pixels: npt.NDArray[np.intp],
    shape: tuple[int, int],
    judged: npt.NDArray[np.intp] | None = None,
) -> F32:
    """The ``values`` of each judged point's 3x3 neighbours in the (sampled) image, (9, N):
    NaN where a neighbour has none (``pixels``: the points' flat indices in an image of
    ``shape``; ``judged``: indices into the points, all by default)."""
    h, w = shape
    padded = np.full((h + 2) * (w + 2), np.nan, np.float32)  # the image with a NaN border
    padded[pixels + 2 * (pixels // w) + w + 3] = values  # one row and column in
    at = pixels if judged is None else pixels[judged]
    centre = at + 2 * (at // w) + w + 3
    out: F32 = np.empty((9, len(at)), np.float32)
    for k, (dr, dc) in enumerate((dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)):
        np.take(padded, centre + (dr * (w + 2) + dc), out=out[k])
    return out


def without_bodies(
    wall_range: F32, sure: npt.NDArray[np.bool_], column_rad: float, width_m: float
) -> F32:
    """The wall's range without the runs of columns that step nearer than the column before
    them and back after them by more than one reading's depth spread, are at most
    ``width_m`` (a person's) wide and hold no reading higher than anyone (``sure``): there
    the image's top edge cuts a body standing before the wall, whose range is not the wall's
    (NaN: bridged like a head's gap). A flat wall's range changes smoothly across columns."""
    known = np.flatnonzero(np.isfinite(wall_range))
    values = wall_range[known].astype(np.float64)
    jump = np.diff(values) / (values[:-1] ** 2 * DEPTH_SPREAD_PER_M2)
    out = wall_range.copy()
    ups = np.flatnonzero(jump > 1)
    for down in np.flatnonzero(jump < -1):
        after = ups[ups > down]
        if not len(after):
            break
        run = known[down + 1 : after[0] + 1]
        wide = (run[-1] - run[0] + 1) * column_rad * float(values[down])
        if wide <= width_m and not sure[run].any():
            out[run] = np.nan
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
    left, right = known[gaps], known[gaps + 1]
    near = np.minimum(wall_range[left], wall_range[right]).astype(np.float64)
    narrow = (right - left) * column_rad * near <= width_m
    # every column of the narrow gaps at once: np.interp over the known columns takes each
    # between its gap's two ends, by the same slope and arithmetic as on those two alone
    fill = np.zeros(len(wall_range) + 1, np.intp)
    np.add.at(fill, left[narrow] + 1, 1)
    np.add.at(fill, right[narrow], -1)
    between = np.flatnonzero(np.cumsum(fill[:-1]))
    out[between] = np.interp(between, known, wall_range[known])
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


def leading(
    near: F32, limits: F32, count: npt.NDArray[np.intp] | None = None
) -> npt.NDArray[np.bool_]:
    """Per point (columns of ``near``: its neighbours' leads, NaN where none), True when more
    than half of its neighbours with a lead, and their mean lead, exceed its ``limits``: the
    majority keeps a stray reading or a body's edge from carrying the wall beside it, the
    mean is free of the sensor's rounding. ``count``: each point's neighbours with a lead,
    when the caller has counted them already."""
    if count is None:
        count = column_counts(np.isfinite(near))
    mean = np.nansum(near, axis=0) / np.maximum(count, 1)
    out: npt.NDArray[np.bool_] = (2 * column_counts(near > limits) > count) & (mean > limits)
    return out


def column_means(columns: npt.NDArray[np.intp], values: F32, medians: F32) -> tuple[F32, F32]:
    """Per column, the mean of ``values`` within one reading's depth spread of the column's
    median (``medians``; NaN in a column without values), and how many it averages (NaN
    there): the readings are rounded to disparity steps (8 cm at 5 m) and their median keeps
    up to half a step of that rounding, while the sensor's noise dithers it out of their mean."""
    near = np.abs(values - medians[columns]) <= medians[columns] ** 2 * DEPTH_SPREAD_PER_M2
    count = np.bincount(columns[near], minlength=len(medians)).astype(np.float32)
    total = np.bincount(columns[near], values[near], minlength=len(medians))
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(count > 0, total / count, np.nan).astype(np.float32)
    return means, np.where(count > 0, count, np.nan).astype(np.float32)


def smoothed(wall_range: F32, count: F32, window: int = 5) -> tuple[F32, F32]:
    """The wall's range in each column with one averaged over the columns with one among the
    ``window`` around it, and the readings that average holds (NaN where none): a flat wall's
    range changes smoothly across its columns (0.3 deg a column, 3 cm at 6 m) and its average
    keeps that change, while the few readings of one column (the top row's) are noisy. The
    window was chosen on the tuning seeds: 7 columns bias a corridor's grazing side wall, whose
    range curves across them, 3 keep more of the noise."""
    known = np.isfinite(wall_range)
    kernel = np.ones(window)
    total = np.convolve(np.where(known, wall_range, 0.0), kernel, "same")
    columns = np.convolve(known.astype(np.float64), kernel, "same")
    readings = np.convolve(np.where(known, count, 0.0), kernel, "same")
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(known, total / columns, np.nan).astype(np.float32)
    return out, np.where(known, readings, np.nan).astype(np.float32)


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
