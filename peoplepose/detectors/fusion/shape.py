"""A depth blob's body shape from its 3-D points: a head above wider shoulders, at a person's
height above the floor.

The points are seen in floor coordinates; widths run across the line of sight (what the
camera sees of a body: the shoulders of a person facing it, the chest's depth side-on).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.ground import GroundPlane
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.stats import finite_rows, median, percentile, percentiles
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

F64 = npt.NDArray[np.float64]
PERSON = "person"  # a head above shoulders at a person's height
FLAT = "flat"  # a top wider than a head and than what is below it: no head
MAX_POINTS = 3000  # points sampled from a mask: widths to a centimetre need no more
MIN_SLICE_POINTS = 12  # a slice with fewer points has no width to measure
LAYER_M = 0.025  # the head slice is measured in layers this thick (a sixth of a head's height)
MIN_LAYER_POINTS = 5  # a layer with fewer points has no width to measure
NEARER_M = 0.3  # in front of a body: nearer than its front-to-back depth (chest 0.2-0.3 m)
BESIDE_PX = 6  # beside a body: the pixels a Kinect loses at a silhouette's edge, and a sample
HIDDEN_ROWS_FRAC = 1 / 3  # hidden below the head: one shoulder's rows of the body's rows


@dataclass(frozen=True)
class Outline:
    """A blob's outline: the top's height above the floor and the widths across the line of
    sight of its head slice and its shoulder slice (NaN when a slice holds too few points)."""

    top_m: float
    head_m: float
    shoulders_m: float
    points: int
    hidden: bool = False  # something nearer stands beside the body below the head


def _width(lateral: F64) -> float:
    """The extent of points across the line of sight (2nd to 98th percentile), NaN for few."""
    if len(lateral) < MIN_SLICE_POINTS:
        return float("nan")
    lo, hi = percentiles(lateral, (2.0, 98.0))
    return float(hi - lo)


def layered_width(
    lateral: F64, below: F64, top: float, bottom: float, min_points: int = MIN_LAYER_POINTS
) -> float:
    """The median width of the ``LAYER_M`` layers between ``top`` and ``bottom`` metres
    under the blob's top (layers of fewer than ``min_points`` unmeasured; NaN for fewer than
    two measured): a head is that wide through its height, where a pole with a coat hanging on
    it is wide only where the coat starts."""
    widths = []
    for start in np.arange(top, bottom - 1e-9, LAYER_M):
        layer = lateral[(below >= start) & (below < start + LAYER_M)]
        if len(layer) >= min_points:
            widths.append(float(layer.max() - layer.min()))
    return median(widths) if len(widths) >= 2 else float("nan")


def outline(
    pose: PeoplePose,
    frame: Frame,
    plane: GroundPlane,
    head_m: tuple[float, float] = (0.05, 0.15),
    shoulders_m: tuple[float, float] = (0.25, 0.45),
) -> Outline | None:
    """The outline of a detection's mask points, None when its mask has no depth.

    ``head_m``: the slice (metres below the top) that holds the head at its widest;
    ``shoulders_m``: the slice that holds the shoulders.
    """
    if pose.user is None or pose.mask_pixels == 0:
        return None
    flat = geo.mask_indices(pose.user)
    ys, xs = geo.index_pixels(flat[:: max(1, len(flat) // MAX_POINTS)], pose.user.shape[1])
    columns = xs + pose.offset_x
    points = geo.pixels_to_points(frame, columns, ys + pose.offset_y)
    valid = finite_rows(points)
    if valid.sum() < MIN_SLICE_POINTS:
        return None
    points, columns, rows = points[valid], columns[valid], (ys + pose.offset_y)[valid]
    _, heights = floor_coordinates(points, plane)
    # across the line of sight at the blob's depth: the pixels' columns, not each point's own
    # x, which the mixed depths at a silhouette's edge (flying pixels) push outwards
    cam = frame.camera
    z = median(points[:, 2])
    lateral = ((columns - cam.cx) / cam.fx * z).astype(np.float64)
    top = percentile(heights, 99.0)
    below = top - heights
    head = layered_width(lateral, below, *head_m)
    lo, hi = shoulders_m
    shoulders = _width(lateral[(below >= lo) & (below <= hi)])
    body = below >= head_m[1]
    hidden = _hidden(frame, rows[body], columns[body], z)
    return Outline(top, head, shoulders, len(points), hidden)


def _hidden(
    frame: Frame, rows: npt.NDArray[np.intp], columns: npt.NDArray[np.intp], z: float
) -> bool:
    """True when, on at least ``HIDDEN_ROWS_FRAC`` of the image rows of a body's points
    (``rows``, ``columns``; the body ``z`` metres away), something nearer by more than a body's
    depth stands within ``BESIDE_PX`` pixels of its left or right end: a person crossing
    behind another, whose shoulders' width the outline cannot see."""
    if len(rows) == 0:
        return False
    lines, inverse = np.unique(rows, return_inverse=True)
    left = np.full(len(lines), np.iinfo(np.intp).max, np.intp)
    right = np.full(len(lines), -1, np.intp)
    np.minimum.at(left, inverse, columns)
    np.maximum.at(right, inverse, columns)
    depth = geo.depth_of(frame)
    width = depth.shape[1]
    offsets = np.arange(1, BESIDE_PX + 1)
    probes = np.concatenate([left[:, None] - offsets, right[:, None] + offsets], axis=1)
    inside = (probes >= 0) & (probes < width)
    seen = depth[lines[:, None], np.clip(probes, 0, width - 1)]
    with np.errstate(invalid="ignore"):
        nearer = inside & (seen < z - NEARER_M)
    return bool(nearer.any(axis=1).mean() >= HIDDEN_ROWS_FRAC)


@dataclass(frozen=True)
class BodyLimits:
    """What a person's outline looks like (metres; every bound from the human body)."""

    head_min_m: float
    head_max_m: float
    top_min_m: float
    top_max_m: float
    shoulder_ratio: float
    hidden_shoulders: bool = False  # a head-wide top counts without shoulders hidden from view

    def person(self, shape: Outline) -> bool:
        """True when ``shape`` is a head above shoulders at a person's height: the head as
        wide as a head is from the front or the side, the shoulders no narrower than
        ``shoulder_ratio`` of it (with ``hidden_shoulders``, unless something nearer hides
        them), the top at a seated or standing person's height."""
        if not self.top_min_m <= shape.top_m <= self.top_max_m:
            return False
        if not self.head_min_m <= shape.head_m <= self.head_max_m:  # False for NaN too
            return False
        if shape.hidden and self.hidden_shoulders:
            return True
        return bool(shape.shoulders_m >= self.shoulder_ratio * shape.head_m)

    def flat(self, shape: Outline) -> bool:
        """True when ``shape`` has no head: its top slice is wider than any head and about as
        wide as the slice below it, within ``shoulder_ratio`` (the top of a cupboard, a wall,
        a bush), where a person's head is narrower than the shoulders and two heads side by
        side are narrower than their two pairs of shoulders."""
        return bool(
            shape.head_m > self.head_max_m
            and shape.head_m >= self.shoulder_ratio * shape.shoulders_m
        )

    def verdict(self, shapes: list[Outline], whole: list[Outline]) -> str:
        """``PERSON`` when one of a group's outlines is a person's, ``FLAT`` when all its
        ``whole`` ones (those not cut at the top; one or more) have no head, else ``""``."""
        if any(self.person(s) for s in shapes):
            return PERSON
        return FLAT if whole and all(self.flat(s) for s in whole) else ""
