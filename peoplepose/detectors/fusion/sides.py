"""People cut by a side of the view: the slices of a body that tabletop's blob size leaves out.

A person at the left or right edge of the view, head and torso beyond it (the outer one of a
group walking abreast), shows the camera an arm and a leg: pieces smaller than tabletop's
smallest blob, too thin for ppm's dense cells, often apart at the depth edges. Here the depth
blobs formed as tabletop forms them (inside its clamp, off the floor, cut at the depth edges)
but smaller than its ``min_blob_px`` are gathered when they touch a side of the depth in
view, with the small blobs within a body's reach of them over the floor. A gathering is a
person's slice when it stands on the floor (or goes on below the image), its top reaches an
adult's shoulder (a hanging arm's top) and no higher than a head, and its floor extent fits
one body. A piece reaching tabletop's clamp is cut by it (its size unknown), not a slice.
It stands for the person at the median point of its pixels, where DESIGN.md's
scoring puts a person seen in part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.depth import full_size
from peoplepose.detectors.fusion.domain import FrameDomain, attribute_m
from peoplepose.detectors.fusion.groups import Hit
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.poses import fmt, pose_from_mask
from peoplepose.detectors.stats import median
from peoplepose.detectors.tabletop import REFERENCE_PIXELS, TabletopParams
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose, PeoplePoseList

SIDE = "side"  # the source name of these proposals in fusion's groups
MIN_PIECE_PX = 20  # full-resolution pixels: the scoring's "a few valid depth pixels" (truth)
LOW_PCT, TOP_PCT = 1.0, 98.0  # a slice's lowest and top points: percentiles, not single noise
F64 = npt.NDArray[np.float64]
LIMB_M = 0.08  # an arm's or a leg's thickness, 0.08-0.15 m: a slice shows one (a pole less)
SLICE_M = 0.3  # a body cut to under half: half the shoulders and an arm, or the chest's depth


@dataclass(frozen=True)
class SliceLimits:
    """What a body's slice at a side of the view looks like, metres (FusionParams' sources)."""

    reach_m: float  # pieces of one slice are this close over the floor
    min_top_m: float
    max_top_m: float
    max_extent_m: float  # the slice's floor extent, along and across the view
    max_depth_m: float  # a piece reaching this deep is cut by tabletop's clamp: not a slice
    leg_top_m: float = np.inf  # a leg alone (its top under min_top_m) reaches this high
    foot_m: float = 0.0  # ... from a foot this close to the floor


@dataclass
class _Piece:
    """One small depth blob: its crop mask, box, points and where it stands over the floor."""

    crop: npt.NDArray[np.bool_]
    box: tuple[int, int, int, int]
    points: F64
    floor_xy: F64
    heights: F64
    centre: F64
    at_side: bool


def side_found(
    frame: Frame,
    small: Frame,
    plane: geo.GroundPlane,
    table: TabletopParams,
    limits: SliceLimits,
    step: int,
) -> PeoplePoseList:
    """The body slices at the sides of ``frame`` found on its sub-sampled depth ``small``
    (every ``step``-th pixel; its depth edges shared by fusion), with tabletop's clamp, floor
    margin, blob size and floor gap (``table``), at full size."""
    found = side_slices(small, plane, table, limits, MIN_PIECE_PX / step**2)
    out = PeoplePoseList(SIDE, found, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
    return full_size(out, frame, step)


def side_slices(
    frame: Frame,
    plane: geo.GroundPlane,
    table: TabletopParams,
    limits: SliceLimits,
    min_piece_px: float,
) -> list[PeoplePose]:
    """The body slices of a (sub-sampled) frame at the sides of its depth in view."""
    depth = geo.depth_of(frame)
    seen = np.flatnonzero(np.isfinite(depth).any(axis=0))
    if len(seen) == 0:
        return []
    heights = plane.height_image(frame)
    with np.errstate(invalid="ignore"):
        keep = (depth >= table.min_depth_m) & (depth <= table.max_depth_m)
        keep &= heights > table.floor_margin_m
    keep &= geo.depth_canny(frame, table.canny_low, table.canny_high) > 0
    labels, kept, stats = geo.kept_components(keep, max(1, round(min_piece_px)))
    largest = table.min_blob_px * depth.size / REFERENCE_PIXELS  # tabletop's own blobs
    pieces = [
        _piece(frame, plane, labels, label, stats[label], (int(seen[0]), int(seen[-1])))
        for label in kept
        if stats[label, 4] < largest
    ]
    pieces = [p for p in pieces if float(p.points[:, 2].max()) < limits.max_depth_m]
    bottom = frame.shape[0] * (1.0 - table.bottom_edge_frac)
    people = []
    for gathered in _gather(pieces, limits.reach_m):
        heights_m = np.concatenate([p.heights for p in gathered])
        extent = np.ptp(np.concatenate([p.floor_xy for p in gathered]), axis=0)
        low = float(np.percentile(heights_m, LOW_PCT))
        top = float(np.percentile(heights_m, TOP_PCT))
        below = any(p.box[1] + p.box[3] >= bottom for p in gathered)
        if not (low <= table.max_floor_gap_m or below):
            continue
        leg = limits.leg_top_m <= top < limits.min_top_m and low <= limits.foot_m
        if not (limits.min_top_m <= top <= limits.max_top_m or leg):
            continue
        if float(extent.max()) > limits.max_extent_m:
            continue
        people.append(_pose(frame, gathered, top))
    return people


def side_cut_ppm(hits: list[Hit], domain: FrameDomain, p: FusionParams) -> bool:
    """True when one of a group's ``hits`` is a ppm cluster that is a body's slice at a side
    of the view: its box reaches the side, stands upright (taller than wide) inside tabletop's
    clamp, and its floor extents are a limb's or a half body's (LIMB_M to SLICE_M; with
    ``side_ppm_stride`` its width across the line of sight, a stride's thickness along it);
    the blob tabletop forms there is under its smallest blob."""
    return any(h.source == "ppm" and _ppm_slice(h, domain, p) for h in hits)


def _ppm_slice(hit: Hit, domain: FrameDomain, p: FusionParams) -> bool:
    box = hit.pose.bbox
    width, thickness = attribute_m(hit.pose, "width_m"), attribute_m(hit.pose, "thickness_m")
    if p.side_ppm_stride:
        slice_ok = width <= SLICE_M and thickness <= p.max_thickness_m
    else:
        slice_ok = max(width, thickness) <= SLICE_M
    slice_ok = slice_ok and max(width, thickness) >= LIMB_M
    return (
        domain.cut_side(box, p)
        and box[3] >= box[2]
        and float(hit.position[2]) <= domain.clamp_m - p.clamp_margin_m
        and slice_ok
    )


def _piece(
    frame: Frame,
    plane: geo.GroundPlane,
    labels: npt.NDArray[np.int32],
    label: int,
    stat: npt.NDArray[np.int32],
    seen: tuple[int, int],
) -> _Piece:
    """A small blob of the label image, and whether it reaches the first or last column of
    the depth in view (``seen``)."""
    x, y, w, h = (int(v) for v in stat[:4])
    crop = labels[y : y + h, x : x + w] == label
    ys, xs = np.nonzero(crop)
    points = geo.pixels_to_points(frame, xs + x, ys + y)
    floor_xy, heights = floor_coordinates(points, plane)
    at_side = x <= seen[0] + 1 or x + w - 1 >= seen[1] - 1
    centre = np.array([median(floor_xy[:, 0]), median(floor_xy[:, 1])])  # np.median's, by axis
    return _Piece(crop, (x, y, w, h), points, floor_xy, heights, centre, at_side)


def _gather(pieces: list[_Piece], reach_m: float) -> list[list[_Piece]]:
    """Pieces at a side, largest first, each with the pieces within ``reach_m`` of it over
    the floor (a piece joins the first such gathering)."""
    order = sorted(pieces, key=lambda p: (not p.at_side, -len(p.heights)))
    gatherings: list[list[_Piece]] = []
    for piece in order:
        near = [g for g in gatherings if np.hypot(*(g[0].centre - piece.centre)) <= reach_m]
        if near:
            near[0].append(piece)
        elif piece.at_side:
            gatherings.append([piece])
    return gatherings


def _pose(frame: Frame, gathered: list[_Piece], top: float) -> PeoplePose:
    """The person a slice stands for: the median point of its pixels, its pieces' mask."""
    x0 = min(p.box[0] for p in gathered)
    y0 = min(p.box[1] for p in gathered)
    x1 = max(p.box[0] + p.box[2] for p in gathered)
    y1 = max(p.box[1] + p.box[3] for p in gathered)
    crop = np.zeros((y1 - y0, x1 - x0), np.bool_)
    for p in gathered:
        x, y, w, h = p.box
        crop[y - y0 : y - y0 + h, x - x0 : x - x0 + w] |= p.crop
    position = np.median(np.concatenate([p.points for p in gathered]), axis=0)
    attributes = {"height_m": fmt(top), "side_slice": "true"}
    return pose_from_mask(frame, crop, position, 1.0, attributes, (x0, y0, x1 - x0, y1 - y0))
