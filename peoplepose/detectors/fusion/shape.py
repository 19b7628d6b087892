"""A depth blob's body shape from its 3-D points: a head above wider shoulders, at a person's
height above the floor.

The points are seen in floor coordinates; widths run across the line of sight (what the
camera sees of a body: the shoulders of a person facing it, the chest's depth side-on).
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.ground import GroundPlane
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.stats import median, percentile, percentiles
from peoplepose.detectors.walls import DEPTH_SPREAD_PER_M2
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

F64 = npt.NDArray[np.float64]
PERSON = "person"  # a head above shoulders at a person's height
FLAT = "flat"  # a top wider than a head and than what is below it: no head
PEDESTAL = "pedestal"  # low, a top wider than a head, a trunk narrower than the shoulders
PLANE = "plane"  # a front in one vertical plane, without a head: a cabinet's face, a wall
POLE = "pole"  # a stem thinner than any leg under it: a coat stand's pole, a plant's stalk
MAX_POINTS = 3000  # points sampled from a mask: widths to a centimetre need no more
MIN_SLICE_POINTS = 12  # a slice with fewer points has no width to measure
LAYER_M = 0.025  # the head slice is measured in layers this thick (a sixth of a head's height)
MIN_LAYER_POINTS = 5  # a layer with fewer points has no width to measure
NEARER_M = 0.3  # in front of a body: nearer than its front-to-back depth (chest 0.2-0.3 m)
BESIDE_PX = 6  # beside a body: the pixels a Kinect loses at a silhouette's edge, and a sample
# beside a silhouette, past a Kinect's shadow (525 px x 0.075 m x (1/z - 1/z_behind): 7 px for
# a body at 3 m before a wall at 6 m) and the edge it loses
SHADOW_PX = 24
HIDDEN_ROWS_FRAC = 1 / 3  # hidden below the head: one shoulder's rows of the body's rows
STEM_FLOOR_M = 0.15  # a stem is measured from this high (over feet, a base, a pot's rim)...
HIPS_M = 0.8  # ...to this far under the top: a standing adult's hips, a seated one's seat
MIN_STEM_LAYERS = 4  # a stem measured in fewer layers (a tenth of a metre) is not measured
STEM_QUANTILE = 10.0  # percentile of its layers' widths a stem is as narrow as (not one layer)
FRONT_POINTS = 400  # points a front's flatness is judged on: a share to a few percent
FRONT_COARSE_DEG = 10.0  # bearings first tried for a flat front
FRONT_STEP_DEG = 2.0  # then around the best: a metre-wide face within a centimetre
_FINE_BEARINGS = np.radians(np.arange(-FRONT_COARSE_DEG, FRONT_COARSE_DEG + 1e-9, FRONT_STEP_DEG))


@dataclass(frozen=True)
class Outline:
    """A blob's outline: the top's height above the floor and the widths across the line of
    sight of its head slice and its shoulder slice (NaN when a slice holds too few points)."""

    top_m: float
    head_m: float
    shoulders_m: float
    points: int
    hidden: bool = False  # something nearer stands beside the body below the head
    trunk_m: float = float("nan")  # width of the trunk slice, below the shoulders
    front_frac: float = float("nan")  # share of the points on one vertical plane (front_fraction)
    stem_m: float = float("nan")  # how narrow it stands under the hips (stem_width)
    corner_frac: float = float("nan")  # on two faces at right angles (corner_fraction)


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
    starts = np.arange(top, bottom - 1e-9, LAYER_M)
    if len(starts) == 0:
        return float("nan")
    # the points of any layer first (every layer ends at or before the last one's end)
    inside = (below >= starts[0]) & (below < starts[-1] + LAYER_M)
    lateral, below = lateral[inside], below[inside]
    widths = []
    for start in starts:
        layer = lateral[(below >= start) & (below < start + LAYER_M)]
        if len(layer) >= min_points:
            widths.append(float(layer.max() - layer.min()))
    return median(widths) if len(widths) >= 2 else float("nan")


def _held(points: F64, bearings: F64, band: float) -> tuple[int, float]:
    """The most of ``points`` (N x 2) within ``band`` across one of the vertical planes with
    normals at ``bearings`` (radians), and that plane's bearing."""
    across = np.sort(points @ np.stack([np.cos(bearings), np.sin(bearings)]), axis=0)
    across -= across[0]
    # the bearings' sorted offsets one after another, each past the last: one sorted array
    stride = float(across[-1].max()) + band + 1.0
    flat = (across + stride * np.arange(len(bearings))).T.ravel()
    held = np.searchsorted(flat, flat + band, side="right") - np.arange(len(flat))
    best = int(np.argmax(held))
    return int(held[best]), float(bearings[best // len(points)])


def front_fraction(ground: F64, z: float) -> float:
    """The largest share of a blob's points (``ground``: floor coordinates, N x 2) within the
    sensor's depth spread (``walls.DEPTH_SPREAD_PER_M2`` x z^2, half of it either side) of
    one vertical plane: bearings every ``FRONT_COARSE_DEG``, then every ``FRONT_STEP_DEG``
    around the best; NaN for too few points. A body's front has relief (a chest 0.2-0.3 m
    deep, the head and arms before or behind it), a cabinet's face or a wall none."""
    return _front_share(_best_front(ground, z))


@dataclass(frozen=True)
class _Front:
    """The vertical plane holding most of a blob's (subsampled) ``points`` within ``band``:
    its normal's ``bearing`` (radians) and the number of points it ``held``."""

    points: F64
    band: float
    held: int
    bearing: float


def _best_front(ground: F64, z: float) -> _Front | None:
    """The best vertical plane of a blob's floor coordinates (N x 2) seen ``z`` metres away:
    bearings every ``FRONT_COARSE_DEG``, then every ``FRONT_STEP_DEG`` around the best; None
    for too few points."""
    if len(ground) < MIN_SLICE_POINTS:
        return None
    points = ground[:: max(1, len(ground) // FRONT_POINTS)]
    band = DEPTH_SPREAD_PER_M2 * z * z
    _, coarse = _held(points, np.radians(np.arange(0.0, 180.0, FRONT_COARSE_DEG)), band)
    held, bearing = _held(points, coarse + _FINE_BEARINGS, band)
    return _Front(points, band, held, bearing)


def _in_band(points: F64, bearing: float, band: float) -> npt.NDArray[np.bool_]:
    """The points (N x 2) within ``band`` of the vertical plane with its normal at ``bearing``
    (radians) that holds the most of them (``_held``'s plane at that bearing)."""
    across: F64 = points @ np.array([np.cos(bearing), np.sin(bearing)])
    ordered = np.sort(across)
    held = np.searchsorted(ordered, ordered + band, side="right") - np.arange(len(ordered))
    low = float(ordered[int(np.argmax(held))])
    inside: npt.NDArray[np.bool_] = (across >= low) & (across <= low + band)
    return inside


def corner_fraction(ground: F64, z: float) -> float:
    """The share of a blob's points (``ground``: floor coordinates, N x 2) within the sensor's
    depth spread of one vertical plane (as ``front_fraction``) or of a second one at right
    angles to it (within ``FRONT_COARSE_DEG``) that holds the most of the rest: a box seen
    across one of its vertical edges (a cupboard turned from the camera, a room's corner)
    shows two faces, where a body's front and sides are rounded; NaN for too few points."""
    return _corner_share(_best_front(ground, z))


def _front_share(front: _Front | None) -> float:
    """``front_fraction`` of a blob's best vertical plane (None: too few points, NaN)."""
    return float("nan") if front is None else front.held / len(front.points)


def _corner_share(front: _Front | None) -> float:
    """``corner_fraction`` of a blob's best vertical plane (None: too few points, NaN)."""
    if front is None:
        return float("nan")
    rest = front.points[~_in_band(front.points, front.bearing, front.band)]
    if len(rest) == 0:
        return 1.0
    second, _ = _held(rest, front.bearing + np.pi / 2 + _FINE_BEARINGS, front.band)
    return (front.held + second) / len(front.points)


def stem_width(lateral: F64, heights: F64, top: float, layers: int = 0) -> float:
    """How narrow a blob stands under its hips: the ``STEM_QUANTILE`` percentile of the widths
    of its ``LAYER_M`` layers (of ``MIN_LAYER_POINTS`` or more) from ``STEM_FLOOR_M`` over the
    floor to ``HIPS_M`` under its ``top``, or with ``layers`` the ``layers``-th narrowest
    (as narrow as it stands over that many layers); NaN with fewer than ``MIN_STEM_LAYERS``
    (or ``layers``) layers in view (legs hidden by furniture). A person's legs are nowhere
    narrower than an ankle (0.06-0.075 m)."""
    starts = np.arange(STEM_FLOOR_M, top - HIPS_M - 1e-9, LAYER_M)
    # each layer a run of the points sorted by height: from the first at or over its start to
    # the first at or over its end
    order = np.argsort(heights, kind="stable")
    lateral, heights = lateral[order], heights[order]
    lows, ends = np.searchsorted(heights, starts), np.searchsorted(heights, starts + LAYER_M)
    full = ends - lows >= MIN_LAYER_POINTS
    if np.count_nonzero(full) < max(MIN_STEM_LAYERS, layers):
        return float("nan")
    # each layer's max - min (np.ptp's) in one reduceat: its run [low, end) at the even
    # indexes (an end may be the last point's index + 1: one point more, never reduced)
    runs = np.column_stack([lows[full], ends[full]]).ravel()
    padded = np.append(lateral, 0.0)
    widths = (np.maximum.reduceat(padded, runs) - np.minimum.reduceat(padded, runs))[::2]
    if layers > 0:
        return float(np.partition(widths, layers - 1)[layers - 1])
    return percentile(np.array(widths), STEM_QUANTILE)


@dataclass
class _Blob:
    """A mask's points as an outline measures them (``z``: their median depth), with what it
    measured of them (``front``, ``stem``: None until first asked)."""

    shape: Outline
    z: float
    ground: F64
    heights: F64
    below: F64
    lateral: F64
    rows: npt.NDArray[np.intp]
    columns: npt.NDArray[np.intp]
    front: float | None = None
    stems: dict[tuple[bool, int], float] = field(default_factory=dict)  # by (ends, layers)
    corner: float | None = None


Slices = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
# the outlines of the last frame outlined (per thread; a weak reference to it): one frame's
# blobs held at a time, not every frame's that a caller keeps
_MEMO = threading.local()


def _memo_of(
    frame: Frame,
) -> dict[tuple[object, ...], tuple[PeoplePose, GroundPlane, _Blob | None]]:
    """The outline memo of ``frame``, a new one when it is not the last frame outlined."""
    last = getattr(_MEMO, "frame", None)
    if last is None or last() is not frame:
        _MEMO.frame, _MEMO.outlines = weakref.ref(frame), {}
    memo: dict[tuple[object, ...], tuple[PeoplePose, GroundPlane, _Blob | None]] = _MEMO.outlines
    return memo


def outline(
    pose: PeoplePose,
    frame: Frame,
    plane: GroundPlane,
    head_m: tuple[float, float] = (0.05, 0.15),
    shoulders_m: tuple[float, float] = (0.25, 0.45),
    trunk_m: tuple[float, float] = (0.5, 0.7),
    front: bool = False,
    stem: bool = False,
    corner: bool = False,
    stem_ends: bool = False,
    stem_layers: int = 0,
) -> Outline | None:
    """The outline of a detection's mask points, None when its mask has no depth.

    ``head_m``: the slice (metres below the top) that holds the head at its widest;
    ``shoulders_m``: the slice that holds the shoulders; ``trunk_m``: the slice under them
    (chest to waist standing, the trunk seated), with the arms hanging beside it; ``front``,
    ``stem``: also measure ``front_frac`` and ``stem_m`` (NaN otherwise); ``stem_ends``: judge
    the stem's rows clear past the ends of the mask's own rows (``mask_row_ends``), not of
    its sampled points'; ``stem_layers``: the stem's width as ``stem_width``'s ``layers``.
    Measured once per frame for a pose, plane and slices (memoised for the last frame
    outlined), front and stem when first asked.
    """
    memo = _memo_of(frame)
    key = (id(pose), id(plane), head_m, shoulders_m, trunk_m)
    held = memo.get(key)  # the pose and plane kept with it: their ids stay theirs
    if held is None or held[0] is not pose or held[1] is not plane:
        held = (pose, plane, _measured(pose, frame, plane, (head_m, shoulders_m, trunk_m)))
        memo[key] = held
    blob = held[2]
    if blob is None:
        return None
    z = blob.z
    if (front and blob.front is None) or (corner and blob.corner is None):
        best = _best_front(blob.ground, z)  # searched once for both shares
        if front and blob.front is None:
            blob.front = _front_share(best)
        if corner and blob.corner is None:
            blob.corner = _corner_share(best)
    how = (stem_ends, stem_layers)
    if stem and how not in blob.stems:
        # a strip of a body left in view by something before it is as thin as a pole: only
        # rows with the background beside both their ends tell a stem's width
        legs = np.flatnonzero((blob.heights >= STEM_FLOOR_M) & (blob.below >= HIPS_M))
        rows = blob.rows[legs]
        ends = mask_row_ends(pose, rows) if stem_ends else None
        clear = legs[_against_background(frame, rows, blob.columns[legs], z, ends)]
        blob.stems[how] = stem_width(
            blob.lateral[clear], blob.heights[clear], blob.shape.top_m, stem_layers
        )
    nan = float("nan")
    return replace(
        blob.shape,
        front_frac=blob.front if front and blob.front is not None else nan,
        stem_m=blob.stems[how] if stem else nan,
        corner_frac=blob.corner if corner and blob.corner is not None else nan,
    )


def _measured(pose: PeoplePose, frame: Frame, plane: GroundPlane, slices: Slices) -> _Blob | None:
    """A mask's points and its outline without front and stem (``outline``)."""
    head_m, shoulders_m, trunk_m = slices
    if pose.user is None or pose.mask_pixels == 0:
        return None
    flat = geo.mask_indices(pose.user)
    ys, xs = geo.index_pixels(flat[:: max(1, len(flat) // MAX_POINTS)], pose.user.shape[1])
    columns, rows = xs + pose.offset_x, ys + pose.offset_y
    depth = geo.depth_of(frame)
    # a point is finite where its depth is (its x and y are the depth times finite rays)
    valid = np.isfinite(depth.take(rows * depth.shape[1] + columns))
    if np.count_nonzero(valid) < MIN_SLICE_POINTS:
        return None
    columns, rows = columns[valid], rows[valid]
    points = geo.pixels_to_points(frame, columns, rows)
    ground, heights = floor_coordinates(points, plane)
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
    trunk = _width(lateral[(below >= trunk_m[0]) & (below <= trunk_m[1])])
    body = below >= head_m[1]
    hidden = _hidden(frame, rows[body], columns[body], z)
    shape = Outline(top, head, shoulders, len(points), hidden, trunk)
    return _Blob(shape, z, ground, heights, below, lateral, rows, columns)


def mask_row_ends(
    pose: PeoplePose, rows: npt.NDArray[np.intp]
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """The first and the last image column of ``pose``'s mask on each of ``rows`` (image rows
    the mask holds pixels on)."""
    assert pose.user is not None
    inside = rows - pose.offset_y
    if len(inside) == 0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    low = int(inside.min())  # only the mask's rows from the first asked to the last
    held = pose.user[low : int(inside.max()) + 1] != 0
    first = np.argmax(held, axis=1)
    last = held.shape[1] - 1 - np.argmax(held[:, ::-1], axis=1)
    return first[inside - low] + pose.offset_x, last[inside - low] + pose.offset_x


def _against_background(
    frame: Frame,
    rows: npt.NDArray[np.intp],
    columns: npt.NDArray[np.intp],
    z: float,
    ends: tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]] | None = None,
) -> npt.NDArray[np.bool_]:
    """Per point of a blob (``rows``, ``columns``, in raster order; ``z`` metres away), True
    when the first reading beyond both ends of its image row (within ``SHADOW_PX``, past the
    sensor's shadow and lost edges) is farther than the blob by more than a body's depth
    (``NEARER_M``): the row's width is the blob's own, not what something nearer, a
    neighbour, a lack of readings or the image's side leaves of it. A row's ends are its
    first and last point's columns, or per point the mask row's ``ends`` (left, right): the
    points are one in every few of the mask's pixels, so past the last the next pixel can
    still be the blob's own, which reads as something beside it as near."""
    if len(rows) == 0:
        return np.zeros(0, np.bool_)
    # the points come in raster order: a row's first is its left end, its last its right
    starts = np.flatnonzero(np.diff(rows, prepend=rows[0] - 1))
    lines = rows[starts]
    if ends is None:
        left, right = columns[starts], columns[np.append(starts[1:], len(rows)) - 1]
    else:
        left, right = ends[0][starts], ends[1][starts]
    inverse = np.repeat(np.arange(len(starts)), np.diff(np.append(starts, len(rows))))
    depth = geo.depth_of(frame)
    width = depth.shape[1]
    offsets = np.arange(1, SHADOW_PX + 1)
    clear = np.ones(len(lines), np.bool_)
    for probes in (left[:, None] - offsets, right[:, None] + offsets):
        inside = (probes >= 0) & (probes < width)
        at = lines[:, None] * width + np.clip(probes, 0, width - 1)
        seen = np.where(inside, depth.take(at), np.nan)
        read = np.isfinite(seen)
        first = seen[np.arange(len(lines)), np.argmax(read, axis=1)]
        clear &= read.any(axis=1) & (first > z + NEARER_M)
    return clear[inverse]


def _hidden(
    frame: Frame, rows: npt.NDArray[np.intp], columns: npt.NDArray[np.intp], z: float
) -> bool:
    """True when, on at least ``HIDDEN_ROWS_FRAC`` of the image rows of a body's points
    (``rows``, ``columns``, in raster order; the body ``z`` metres away), something nearer by
    more than a body's depth stands within ``BESIDE_PX`` pixels of its left or right end: a
    person crossing behind another, whose shoulders' width the outline cannot see."""
    if len(rows) == 0:
        return False
    # the points come in raster order: a row's first is its left end, its last its right
    starts = np.flatnonzero(np.diff(rows, prepend=rows[0] - 1))
    lines, left = rows[starts], columns[starts]
    right = columns[np.append(starts[1:], len(rows)) - 1]
    depth = geo.depth_of(frame)
    width = depth.shape[1]
    offsets = np.arange(1, BESIDE_PX + 1)
    probes = np.concatenate([left[:, None] - offsets, right[:, None] + offsets], axis=1)
    inside = (probes >= 0) & (probes < width)
    seen = depth.take(lines[:, None] * width + np.clip(probes, 0, width - 1))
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

    def plane(self, shapes: list[Outline], topped: list[bool], min_frac: float) -> bool:
        """True when one of a group's outlines has at least ``min_frac`` of its points on one
        vertical plane (``front_fraction``; the other sources' blobs of it may take in some
        floor or a neighbour) and none not cut at the top (``topped``) has a head (its top
        slice is wider than any head): a cabinet's face or a wall strip between people. A
        person's front is not that flat; a cut at the top can take the head out of view, so
        a blob cut there is judged by its front alone."""
        return any(s.front_frac >= min_frac for s in shapes) and all(
            cut or s.head_m > self.head_max_m for s, cut in zip(shapes, topped, strict=True)
        )

    def pole(self, shapes: list[Outline], max_m: float, measured_only: bool = False) -> bool:
        """True when every one of a group's outlines (one or more) stands on a stem narrower
        than ``max_m`` (``stem_width``): a coat stand's pole, a plant's stalk; never a
        person's legs. One not measured (its legs out of view, or beside something nearer:
        a mask that holds only part of them) leaves the group as it is, or with
        ``measured_only`` abstains: then every measured one (one or more) must be a pole."""
        if measured_only:
            shapes = [s for s in shapes if not np.isnan(s.stem_m)]
        return bool(shapes) and all(s.stem_m < max_m for s in shapes)  # False for NaN

    def verdict(self, shapes: list[Outline], whole: list[Outline]) -> str:
        """``PERSON`` when one of a group's outlines is a person's, ``FLAT`` when all its
        ``whole`` ones (those not cut at the top; one or more) have no head, else ``""``."""
        if any(self.person(s) for s in shapes):
            return PERSON
        return FLAT if whole and all(self.flat(s) for s in whole) else ""
