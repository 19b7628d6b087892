"""tabletop: every blob standing on the ground plane is a person (Ramey et al. 2017)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.floor import (
    FloorHoldingDetector,
    fallback_height_param,
    floor_from_tf_param,
    hold_floor_param,
    plane_distance_param,
)
from peoplepose.detectors.ground import FloorSettings
from peoplepose.detectors.heads import HeadSplit, floor_coordinates
from peoplepose.detectors.humans import BodyBoxParams, dims_text
from peoplepose.detectors.params import param
from peoplepose.detectors.poses import fmt, pose_from_mask
from peoplepose.detectors.stats import column_extents, percentile
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

REFERENCE_PIXELS = 640 * 480
STATURE_M = 1.75  # an adult's mean stature (anthropometry): the cut keeps what is above it
MAX_HEAD_POINTS = 4000  # the heads are found on at most this many of a blob's pixels
Box = tuple[int, int, int, int]
Mask = npt.NDArray[np.bool_]
Pixels = tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]


@dataclass(frozen=True)
class TabletopParams(BodyBoxParams):
    """Parameters of the tabletop detector (paper values as defaults)."""

    min_depth_m: float = param(0.5, "nearest depth kept (clamp)", lo=0.0, hi=20.0)
    max_depth_m: float = param(
        5.0, "farthest depth kept (clamp; just short of the walls)", 0.0, 20.0
    )
    plane_distance_m: float = plane_distance_param()
    floor_margin_m: float = param(
        0.05, "pixels closer than this to the floor are dropped", 0.0, 1.0
    )
    ground_lower_frac: float = param(
        0.5, "the ground plane is fitted below this image row", 0, 0.95
    )
    ground_step_px: int = param(8, "pixel step of the points the ground plane is fitted on", 1, 32)
    fallback_camera_height_m: float = fallback_height_param()
    canny_low: float = param(30.0, "depth-Canny lower threshold (8-bit scaled depth)", 0, 1000)
    canny_high: float = param(90.0, "depth-Canny upper threshold", 0.0, 1000.0)
    min_blob_px: int = param(3000, "smallest blob at 640x480, scaled with the resolution", 1)
    on_floor: bool = param(
        True, "keep only blobs standing on the floor (lowest point near it, or cut by the bottom)"
    )
    max_floor_gap_m: float = param(0.3, "on_floor: highest allowed lowest point of a blob", 0, 3)
    bottom_edge_frac: float = param(
        0.02, "on_floor: a blob this close to the image bottom may have its feet out of view", 0, 1
    )
    human_size: bool = param(False, "also require the blob's 3-D box to have human dimensions")
    hold_floor: bool = hold_floor_param()
    floor_from_tf: bool = floor_from_tf_param()
    split_heads: bool = param(
        False, "split each blob at its heads (Munaro et al. 2012); off: the paper's blobs"
    )
    table_cut: bool = param(
        False,
        "drop the points below table_cut_m above the floor before forming blobs, so desks and"
        " chair seats do not swallow seated people; blobs then stand on that level; off: paper",
    )
    table_cut_m: float = param(
        0.8,
        "table_cut: desk tops are 0.72-0.76 m high (EN 527 / ISO desk heights), a seated"
        " person's shoulders 1.0-1.1 m and a standing one's hips about 0.9 m (anthropometry)",
        0.0,
        2.0,
    )


class TabletopDetector(FloorHoldingDetector):
    """Depth clamp, ground-plane removal, depth-Canny cuts, big connected components."""

    name = "tabletop"

    def __init__(self, params: TabletopParams | None = None) -> None:
        self.params = params or TabletopParams()
        p = self.params
        settings = FloorSettings(p.plane_distance_m, p.ground_lower_frac, p.ground_step_px)
        super().__init__(settings, p.hold_floor, p.fallback_camera_height_m, p.floor_from_tf)

    def people_on(self, frame: Frame, plane: geo.GroundPlane) -> list[PeoplePose]:
        """The blobs of the frame inside the depth clamp that stand on the floor."""
        p = self.params
        depth = geo.depth_of(frame)
        heights = plane.height_image(frame)
        with np.errstate(invalid="ignore"):
            keep = (depth >= p.min_depth_m) & (depth <= p.max_depth_m)
            keep &= np.abs(heights) > p.floor_margin_m
            if self._cut(plane):
                keep &= heights > p.table_cut_m
        keep &= geo.depth_canny(frame, p.canny_low, p.canny_high) > 0
        scale = depth.size / REFERENCE_PIXELS
        if self._cut(plane):  # a blob keeps the body above the cut, not a whole body
            scale *= max(0.0, 1.0 - p.table_cut_m / STATURE_M)
        labels, kept, stats = geo.kept_components(keep, max(1, round(p.min_blob_px * scale)))
        people = []
        for label in kept:
            x, y, w, h = (int(v) for v in stats[label, :4])
            crop = labels[y : y + h, x : x + w] == label
            for part, box, pixels in self._parts(frame, crop, (x, y, w, h), plane):
                pose = self._pose(frame, part, box, pixels, plane)
                if pose is not None:
                    people.append(pose)
        return people

    def _parts(
        self, frame: Frame, crop: Mask, box: Box, plane: geo.GroundPlane
    ) -> Iterator[tuple[Mask, Box, Pixels]]:
        """The blob (its crop mask in its box), or with ``split_heads`` its parts, one a head;
        each with its pixels' rows and columns in its crop (``np.nonzero`` order)."""
        ys, xs = geo.mask_pixels(crop)
        if not (self.params.split_heads and plane.found):
            yield crop, box, (ys, xs)
            return
        x, y, _, _ = box
        split = HeadSplit()
        step = max(1, int(np.sqrt(len(xs) / MAX_HEAD_POINTS)))
        sample = floor_coordinates(
            geo.pixels_to_points(frame, xs[::step] + x, ys[::step] + y), plane
        )
        owner = None
        if column_extents(sample[0]).max() >= split.min_group_m:
            heads = split.heads(*sample)
            if len(heads) >= 2:
                points = geo.pixels_to_points(frame, xs + x, ys + y)
                owner = split.assign(floor_coordinates(points, plane)[0], heads)
        if owner is None:
            yield crop, box, (ys, xs)
            return
        for k in range(int(owner.max()) + 1):
            px, py = xs[owner == k], ys[owner == k]
            x0, y0 = int(px.min()), int(py.min())
            part = np.zeros((int(py.max()) - y0 + 1, int(px.max()) - x0 + 1), np.bool_)
            part[py - y0, px - x0] = True  # a subset of the crop's pixels, in raster order
            yield part, (x + x0, y + y0, part.shape[1], part.shape[0]), (py - y0, px - x0)

    def _pose(
        self, frame: Frame, crop: Mask, box: Box, pixels: Pixels, plane: geo.GroundPlane
    ) -> PeoplePose | None:
        """The person a blob (or part) stands for, or None when it fails the checks."""
        p = self.params
        x, y, w, h = box
        ys, xs = pixels
        centre = (w - 1) / 2, (h - 1) / 2
        nearest = int(np.argmin((xs - centre[0]) ** 2 + (ys - centre[1]) ** 2))
        position = geo.pixels_to_points(
            frame, xs[nearest : nearest + 1] + x, ys[nearest : nearest + 1] + y
        )[0]
        step = max(1, int(np.sqrt(len(xs) / 2000)))
        pts = geo.pixels_to_points(frame, xs[::step] + x, ys[::step] + y)
        dims, top = geo.box_dims(pts, plane)
        lowest = percentile(plane.heights(pts), 1.0)
        base = p.table_cut_m if self._cut(plane) else 0.0
        if p.on_floor and plane.found and not self._stands(lowest - base, y + h, frame.shape[0]):
            return None
        human = p.human_sized(float(dims[0]), top, float(dims[2]))
        if p.human_size and not human:
            return None
        if base > 0.0:  # the cut kept the body above the desks: its middle is half its top
            up = np.asarray(plane.normal, np.float64)
            position = position + (top / 2 - float(plane.heights(position))) * up
        attributes = {"height_m": fmt(top), "lowest_m": fmt(lowest)}
        attributes |= {"floor_found": str(plane.found).lower()}
        attributes |= dims_text(dims)
        return pose_from_mask(frame, crop, position, 1.0 if human else 0.5, attributes, box)

    def _cut(self, plane: geo.GroundPlane) -> bool:
        """Whether the points below ``table_cut_m`` are dropped (asked for, and a floor seen)."""
        return self.params.table_cut and plane.found

    def _stands(self, lowest: float, bottom: int, rows: int) -> bool:
        """True when a blob stands on the floor: its ``lowest`` point (height above the
        floor, or above the table cut) is within ``max_floor_gap_m`` of it, or above it when
        the blob's ``bottom`` row reaches the bottom of the image (its feet may be out of
        view)."""
        p = self.params
        if lowest < -p.max_floor_gap_m:
            return False
        return lowest <= p.max_floor_gap_m or bottom >= rows * (1.0 - p.bottom_edge_frac)
