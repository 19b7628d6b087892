"""People seated at desks: depth blobs above the desk tops whose top is a seated head.

A person seated behind a desk shows a camera little more than the head and shoulders over
the desk top, often only the head over a monitor. tabletop keeps blobs standing on the floor
and ppm dense columns of points, so neither proposes them. Here the points higher than a desk
top form blobs cut at the depth edges; a blob is a seated person when its top is at a seated
head's height, its top slice is as wide as a head with nothing nearer above it, and below the
head there are shoulders at least as wide, or something nearer or without depth (a monitor,
the desk's far edge) hides the body. A blob reaching the top of the depth in view is cut
there, its top no head's; with ``top_cut_from_m`` (fusion's ``top_cut_bodies``) such a blob at
least that far away (beyond tabletop's clamp, where no depth detector sees a body without its
head) is a person when it spans a body's upper part: as wide as a trunk, its top in view over a
seated head's least height. Every bound comes from the human body or the sensor (FusionParams).

People standing or walking behind a row of desks show the same: an upper body over the desk
top, the legs hidden by the desk's front panel, a chair or a monitor. ppm sees only that part
(too narrow for a person's box, or cut at the desk) and tabletop merges it with the desk. So,
with ``standing_max_m`` above ``top_max_m``, a blob topping a standing head's height is one
too, when the same head and shoulders show and under it the legs do not go on in view (few of
its bottom columns go on at the body's range along the floor) and a third of its columns end
on something nearer or without depth: a body going on below the desk tops in view is a
standing person the depth detectors themselves see. A blob cut by a side of the depth in view
shows the side's widths, not a head's (a cupboard's strip): no standing person. With
``standing_heads`` a head alone at a standing head's height counts too, when something nearer
or without depth (a cupboard, a sofa back) hides what is under it and nothing nearer ends its
rows at the sides (a strip of what stands behind, cut off by a nearer body's edge).

A monitor's edge can hide one shoulder of a seated person: shoulders narrower than the ratio
still count when one side of them stops inside the head's breadth on something nearer or
without depth and the other reaches past the head as far as half a pair of shoulders does
(not for a standing body's top: there a side cut that way is as often a slice of a body
beside a nearer one).

Far away the depth edges cut a body into pieces: the Canny lines at the two sides of a neck
narrower than they are meet across it and part the head from the shoulders. With
``join_pieces`` the pieces within a neck's length of each other whose depths agree are judged
as one blob, and each on its own when that blob is no person (or is cut by a side of the view).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.depth import full_size
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.shape import layered_width
from peoplepose.detectors.heads import floor_coordinates
from peoplepose.detectors.poses import fmt, pose_from_mask
from peoplepose.detectors.stats import median, percentile, percentiles
from peoplepose.detectors.walls import DEPTH_SPREAD_PER_M2
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose, PeoplePoseList

SEATED = "seated"  # the source name of these proposals in fusion's groups
F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.intp]
MIN_LAYER_PX = 3  # a layer (shape.LAYER_M thick) with fewer pixels has no width to measure
HEAD_BREADTH_M = 0.15  # a head's breadth across the face (0.13-0.16 m, anthropometry)
MIN_SLICE_PX = 8  # a shoulder slice with fewer pixels has no width to measure
SURFACE_M = 0.15  # depth within this of the blob's is the same body (a head is 0.2 m deep)
HEAD_SLICE_M = (0.05, 0.15)  # below the top: the head at its widest (brow to mouth)
SHOULDER_SLICE_M = (0.25, 0.45)  # below the top: the shoulders (acromion 0.25-0.3 m down)
HIDDEN_FRAC = 0.8  # of the head's bottom columns, this share must go on into a hidden body
# of a standing body's bottom columns, at most this share may go on below it in view: legs in
# view go on under a quarter or more of them (two legs of 0.12-0.15 m in the 0.55-0.7 m of a
# body with the arms down, less their slanting edges)
GOING_ON_FRAC = 0.2
# and at least this share must end on something nearer or without depth: the hips (0.3-0.35
# m of that width) hidden; the hands' and arms' columns may end over the background
STANDING_HIDDEN_FRAC = 1 / 3
OPEN_FRAC = 0.8  # of the head's top columns, this share must see past it (background)
NOISE_PER_M2 = 1.4e-3  # the depth's noise, 1.4e-3 z^2 m (Khoshelham and Elberink 2012)
NECK_M = 0.15  # a neck's length, chin to the shoulders' top (0.1-0.15 m, anthropometry)
# across the line of sight, a body cut by the top of the view below the head: a trunk side-on
# (a chest 0.2 m deep) to one with the arms at its sides (0.45-0.6 m, and a swing)
TOP_CUT_WIDTH_M = (0.2, 0.7)
# front to back, such a body's readings lie within a trunk's depth (0.2-0.3 m) and the sensor's
# spread at its range (walls.DEPTH_SPREAD_PER_M2 z^2); and it covers at least the least width
# over a head's slice (0.2 x 0.15 m)
TOP_CUT_DEPTH_M = 0.3
TOP_CUT_AREA_M2 = TOP_CUT_WIDTH_M[0] * 0.15
SIDE_PX = 2  # a blob this close to a side of the depth in view is cut by it (edge and erosion)
SAME, FARTHER, NEARER, NO_DEPTH = range(4)  # what lies beyond a blob's edge in a column


@dataclass(frozen=True)
class SeatedLimits:
    """What a seated person's blob looks like, metres (FusionParams holds their sources)."""

    desk_m: float
    top_min_m: float
    top_max_m: float
    head_min_m: float
    head_max_m: float
    shoulder_ratio: float
    max_width_m: float
    min_area_m2: float
    max_depth_m: float
    edge_loss_px: float
    standing_max_m: float = 0.0  # highest top of a standing body hidden below (0: none)
    standing_heads: bool = False  # a standing head alone over something nearer counts too
    hidden_shoulder: bool = False  # one shoulder hidden: judge the other one alone
    join_pieces: bool = False  # blobs that one depth edge's line parts judged as one
    standing_shoulder_ratio: float = 0.0  # a standing top's shoulders over its head (0: the ratio)
    side_span: bool = False  # a blob cut by a side must span a head's slice down the image
    top_cut_from_m: float = 0.0  # nearest depth of a body cut by the top of the view (0: none)
    far_heads: bool = False  # a head-slice layer needs only the pixels a far head leaves


def seated_found(
    frame: Frame,
    small: Frame,
    plane: geo.GroundPlane,
    p: FusionParams,
    canny: tuple[float, float],
    top_cut_from_m: float = 0.0,
) -> PeoplePoseList:
    """The seated people of ``frame`` found on its sub-sampled depth ``small`` (fusion's
    ``depth_step_px``, ``canny`` its depth-edge thresholds), at full size; with
    ``top_cut_from_m`` also bodies cut by the top of the view at least that far away."""
    limits = SeatedLimits(
        p.desk_m,
        p.seated_top_min_m,
        p.seated_top_max_m,
        p.head_min_m,
        p.head_max_m,
        p.seated_shoulder_ratio,
        p.max_width_m,
        p.seated_min_area_m2,
        p.seated_max_depth_m,
        edge_loss_px(p.depth_step_px),
        p.max_height_m if p.standing_behind else 0.0,
        p.standing_heads,
        p.seated_hidden_shoulder,
        p.seated_join_pieces,
        p.standing_shoulder_ratio,
        p.seated_side_span,
        top_cut_from_m,
        p.seated_far_heads,
    )
    found = seated_people(small, plane, geo.depth_canny(small, *canny), limits, frame.camera.fx)
    out = PeoplePoseList(SEATED, found, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
    return full_size(out, frame, p.depth_step_px)


def edge_loss_px(step: int) -> float:
    """Full-resolution pixels a blob's width loses on a depth sub-sampled by ``step``: the
    Canny edge and the 3x3 erosion on each side (4), the pooling (step - 1) and the span of
    the samples' centres (step)."""
    return 4.0 + (step - 1) + step


def seated_people(
    frame: Frame,
    plane: geo.GroundPlane,
    free: npt.NDArray[np.uint8],
    limits: SeatedLimits,
    full_fx: float,
) -> list[PeoplePose]:
    """The seated people of a (sub-sampled) frame over the floor ``plane``; ``free`` is its
    depth-Canny non-edge area, ``full_fx`` the focal length of the full image (the edge loss
    is in its pixels)."""
    depth = geo.depth_of(frame)
    heights = plane.height_image(frame)
    with np.errstate(invalid="ignore"):
        band = (free > 0) & (heights > limits.desk_m) & (depth <= limits.max_depth_m)
    labels, kept, stats = geo.kept_components(band, MIN_SLICE_PX)
    view = (_first_row_with_depth(depth), *_columns_with_depth(depth))
    if limits.join_pieces:  # the joined blobs; a joined blob that fails, piece by piece
        root = _joined(labels, stats, kept, depth, frame.camera.fy)
        members: dict[int, list[int]] = {}
        for label in kept:
            members.setdefault(int(root[label]), []).append(label)
        candidates = list(members.values())
    else:
        candidates = [[label] for label in kept]
    people = []
    while candidates:
        pieces = candidates.pop(0)
        found = _judged(frame, plane, limits, full_fx, (labels, stats), pieces, view)
        if found is not None:
            people.append(found)
        elif len(pieces) > 1:
            candidates += [[k] for k in pieces]
    return people


def _joined(
    labels: npt.NDArray[np.int32],
    stats: npt.NDArray[np.int32],
    kept: list[int],
    depth: F32,
    fy: float,
) -> I64:
    """Per label, the label of the blob it joins (its lowest label): pieces (the ``kept``
    labels) whose boxes lie within a neck's length (``NECK_M``, and the
    erosion's pixel each side) of each other and whose mean depths agree within
    ``SURFACE_M`` and the sensor's noise at that range (``NOISE_PER_M2`` z^2) are one body. A
    far neck is narrower than the two depth edges at its sides: their Canny lines meet across
    it and cut the head from the shoulders."""
    count = len(stats)
    root = np.arange(count, dtype=np.intp)
    big = np.asarray(kept, np.intp)
    if len(big) < 2:
        return root
    valid = (labels > 0) & np.isfinite(depth)
    flat = labels[valid]
    sums = np.bincount(flat, weights=depth[valid].astype(np.float64), minlength=count)
    z = (sums / np.maximum(np.bincount(flat, minlength=count), 1))[big]
    x0, y0 = stats[big, 0], stats[big, 1]
    x1, y1 = x0 + stats[big, 2] - 1, y0 + stats[big, 3] - 1
    gap_x = np.maximum(x0[:, None], x0[None, :]) - np.minimum(x1[:, None], x1[None, :])
    gap_y = np.maximum(y0[:, None], y0[None, :]) - np.minimum(y1[:, None], y1[None, :])
    near = np.minimum(z[:, None], z[None, :])
    reach = NECK_M * fy / np.maximum(near, 1e-6) + 2
    tolerance = SURFACE_M + NOISE_PER_M2 * near * near
    close = (np.maximum(gap_x, gap_y) <= reach) & (np.abs(z[:, None] - z[None, :]) <= tolerance)
    for i, j in zip(*np.nonzero(np.triu(close, 1)), strict=True):
        ri, rj = _root(root, int(big[i])), _root(root, int(big[j]))
        root[max(ri, rj)] = min(ri, rj)
    while True:  # every label straight to its root
        up = root[root]
        if np.array_equal(up, root):
            return root
        root = up


def _root(root: I64, k: int) -> int:
    """The root of ``k`` in the union-find array ``root``."""
    while root[k] != k:
        k = int(root[k])
    return k


def _judged(
    frame: Frame,
    plane: geo.GroundPlane,
    limits: SeatedLimits,
    full_fx: float,
    components: tuple[npt.NDArray[np.int32], npt.NDArray[np.int32]],
    pieces: list[int],
    view: tuple[int, int, int],
) -> PeoplePose | None:
    """The person a blob (the union of the ``pieces`` labels of ``components``: labels,
    stats) is, or None; ``view`` holds the first row and the first and last columns with
    depth."""
    labels, stats = components
    top_row, first, last = view
    boxes = stats[pieces]
    x, y = int(boxes[:, 0].min()), int(boxes[:, 1].min())
    w = int((boxes[:, 0] + boxes[:, 2]).max()) - x
    h = int((boxes[:, 1] + boxes[:, 3]).max()) - y
    area = int(boxes[:, 4].sum())
    cut_top = y <= top_row  # cut by the top of the depth in view: its top no head's
    if cut_top and not limits.top_cut_from_m:
        return None
    inside = labels[y : y + h, x : x + w]
    crop = inside == pieces[0] if len(pieces) == 1 else np.isin(inside, pieces)
    ys, xs = np.nonzero(crop)
    xs, ys = xs + x, ys + y
    depth = geo.depth_of(frame)
    cam = frame.camera
    # the points' depths (their z) first: most blobs are too small for a seated body
    z = median(depth.take(ys * depth.shape[1] + xs).astype(np.float64))
    if area * z * z / (cam.fx * cam.fy) < limits.min_area_m2:
        return None
    points = geo.pixels_to_points(frame, xs, ys)
    side = x <= first + SIDE_PX or x + w - 1 >= last - SIDE_PX
    if side and len(pieces) > 1:  # what a side cuts shows no outline to join pieces into
        return None
    loss = limits.edge_loss_px * z / full_fx
    if cut_top:
        person = None if side else _top_cut(frame, xs, points, plane, limits, loss)
    else:
        person = _seated(frame, (xs, ys), points, plane, limits, loss, side)
    if person is None:
        return None
    seated = person <= limits.top_max_m and not cut_top  # a cut top is no head's height
    attributes = {"height_m": fmt(person), "seated": str(seated).lower()}
    if cut_top:
        attributes["cut_top"] = "true"
    return pose_from_mask(frame, crop, np.median(points, axis=0), 1.0, attributes, (x, y, w, h))


def _seated(
    frame: Frame,
    pixels: tuple[I64, I64],
    points: F64,
    plane: geo.GroundPlane,
    limits: SeatedLimits,
    loss_m: float,
    side: bool = False,
) -> float | None:
    """The top (metres over the floor) of a blob that is a seated (or, with
    ``limits.standing_max_m``, a standing) person, else None; widths get back ``loss_m``, what
    the edges and the erosion take off a silhouette. A blob cut by the left or right side of
    the depth in view (``side``) shows the side's widths, not a head's: no standing person.
    A standing head without shoulders in view counts with ``limits.standing_heads``."""
    xs, ys = pixels
    floor_xy, heights = floor_coordinates(points, plane)
    top = percentile(heights, 99.0)
    standing = limits.top_max_m < top <= limits.standing_max_m and not side
    if not (limits.top_min_m <= top <= limits.top_max_m or standing):
        return None
    if side and limits.side_span and float(np.ptp(points[:, 1])) + loss_m < HEAD_SLICE_M[1]:
        return None  # cut by the side, too short to hold a head's slice: no head to measure
    cam = frame.camera
    z = median(points[:, 2])
    lateral = ((xs - cam.cx) / cam.fx * z).astype(np.float64)
    below = top - heights
    least = _least_layer_px(cam.fx, z, loss_m) if limits.far_heads else MIN_LAYER_PX
    head = layered_width(lateral, below, *HEAD_SLICE_M, least) + loss_m
    if not limits.head_min_m <= head <= limits.head_max_m:
        return None
    if float(np.ptp(lateral)) + loss_m > limits.max_width_m:
        return None
    depth = geo.depth_of(frame)
    reach = max(2, round(0.3 * cam.fy / z))  # a neck and shoulders' height in pixels
    above = _beyond(depth, _column_ends(xs, ys, top=True), -1, z, reach)
    if np.mean((above == FARTHER) | (above == NO_DEPTH)) < OPEN_FRAC:
        return None  # something nearer above: the top is an occlusion's edge, not a head
    lo, hi = SHOULDER_SLICE_M
    slice_px = lateral[(below >= lo) & (below <= hi)]
    shown = len(slice_px) >= MIN_SLICE_PX
    ratio = limits.standing_shoulder_ratio if standing else 0.0
    narrow = shown and float(np.ptp(slice_px)) + loss_m < (ratio or limits.shoulder_ratio) * head
    if narrow and not (
        limits.hidden_shoulder
        and not standing
        and _one_shoulder(
            depth, pixels, (lateral, below), z, reach, head, limits.shoulder_ratio * head, loss_m
        )
    ):
        return None  # shoulders in view: wider than the head, or no head
    if shown and not standing:
        return top
    ends = _column_ends(xs, ys, top=False)
    if standing and not shown:  # a head alone: the body below it hidden by what is nearer
        if not limits.standing_heads:
            return None
        under = _beyond(depth, ends, 1, z, reach)
        hidden = _hidden_share(under) >= HIDDEN_FRAC
        return top if hidden and _clear_beside(depth, xs, ys, z, reach) else None
    if standing:  # the legs hidden by what stands nearer, not going on in view
        forward = float(np.median(floor_xy[:, 1]))
        under = _beyond(plane.forward_image(frame), ends, 1, forward, reach)
        hidden = _hidden_share(under) >= STANDING_HIDDEN_FRAC
        return top if hidden and np.mean(under == SAME) <= GOING_ON_FRAC else None
    under = _beyond(depth, ends, 1, z, reach)
    return top if np.mean(under != FARTHER) >= HIDDEN_FRAC else None


def _least_layer_px(fx: float, z: float, loss_m: float) -> int:
    """The pixels a layer of a head's slice needs at range ``z`` (``fx`` the sub-sampled
    depth's focal length, ``loss_m`` the edges' loss there): as many as a head's breadth
    (``HEAD_BREADTH_M``) leaves in a row, at least 2 (a width), at most ``MIN_LAYER_PX``."""
    left = int((HEAD_BREADTH_M - loss_m) * fx / z)
    return max(2, min(MIN_LAYER_PX, left))


def _top_cut(
    frame: Frame, xs: I64, points: F64, plane: geo.GroundPlane, limits: SeatedLimits, loss_m: float
) -> float | None:
    """The top in view (metres over the floor) of a blob cut by the top of the depth in view
    that is a body's upper part, else None: at least ``limits.top_cut_from_m`` away (nearer,
    tabletop sees such a body), its readings (2nd to 98th percentile) no deeper than a body
    (``TOP_CUT_DEPTH_M``), its area at least ``TOP_CUT_AREA_M2``, its top in view
    over ``top_min_m`` and at most ``standing_max_m``, ``TOP_CUT_WIDTH_M`` wide and reaching
    a head's slice down (the image's top takes nothing off that span, its lower edge half the
    edges' ``loss_m``)."""
    z = median(points[:, 2])
    near, far = percentiles(points[:, 2], (2.0, 98.0))
    if z < limits.top_cut_from_m:
        return None
    if far - near > TOP_CUT_DEPTH_M + DEPTH_SPREAD_PER_M2 * z * z:
        return None  # deeper than a body: a corridor's wall running away, a row of things
    cam = frame.camera
    if len(xs) * z * z / (cam.fx * cam.fy) < TOP_CUT_AREA_M2:
        return None
    _, heights = floor_coordinates(points, plane)
    bottom, top = (float(v) for v in percentiles(heights, (1.0, 99.0)))
    if not limits.top_min_m <= top <= max(limits.standing_max_m, limits.top_max_m):
        return None
    if top - bottom + loss_m / 2 < HEAD_SLICE_M[1]:
        return None  # a band under the image's top: a shelf's or a cupboard's edge
    width = float(np.ptp((xs - cam.cx) / cam.fx * z)) + loss_m
    low, high = TOP_CUT_WIDTH_M
    return top if low <= width <= high else None


def _hidden_share(beyond: I64) -> float:
    """The share of a blob's ends (``_beyond``'s kinds) beyond which something nearer stands or
    no depth follows: what hides the body there."""
    return float(np.mean((beyond == NEARER) | (beyond == NO_DEPTH)))


def _clear_beside(depth: F32, xs: I64, ys: I64, z: float, reach: int) -> bool:
    """True when, on ``OPEN_FRAC`` of a blob's image rows, nothing nearer ends it on the left
    or the right (within ``reach`` pixels): a head's own silhouette, not a strip of what stands
    behind that a nearer body's edge cuts off (beside that body's head)."""
    across = depth.T  # rows as columns: a row's ends are its columns' "tops" there
    left = _beyond(across, _column_ends(ys, xs, top=True), -1, z, reach)
    right = _beyond(across, _column_ends(ys, xs, top=False), 1, z, reach)
    return bool(np.mean((left != NEARER) & (right != NEARER)) >= OPEN_FRAC)


def _one_shoulder(
    depth: F32,
    pixels: tuple[I64, I64],
    placed: tuple[F64, F64],
    z: float,
    reach: int,
    head_m: float,
    span_m: float,
    loss_m: float,
) -> bool:
    """Whether one side of a blob's shoulder slice stops short of the head's side (``head_m``
    wide) on something nearer or without depth (a monitor's edge hides that shoulder) while
    the other reaches half of ``span_m`` (the shoulders' least width) from the head's centre,
    with half the edges' ``loss_m``: one shoulder shown, as wide as half a pair."""
    xs, ys = pixels
    lateral, below = placed
    lo, hi = SHOULDER_SLICE_M
    rows = (below >= lo) & (below <= hi)
    head = (below >= HEAD_SLICE_M[0]) & (below <= HEAD_SLICE_M[1])
    if not head.any():
        return False
    centre = median(lateral[head])
    shown = lateral[rows]
    reaches = (centre - float(shown.min()), float(shown.max()) - centre)
    for side, left in ((0, True), (1, False)):
        other = reaches[1 - side]
        if reaches[side] + loss_m / 2 >= head_m / 2 or other + loss_m / 2 < span_m / 2:
            continue
        ends = _column_ends(ys[rows], xs[rows], top=left)  # rows' left/right ends
        beyond = _beyond(depth.T, ends, -1 if left else 1, z, reach)
        if _hidden_share(beyond) >= HIDDEN_FRAC:
            return True
    return False


def _column_ends(xs: I64, ys: I64, top: bool) -> tuple[I64, I64]:
    """Per column of a blob, its highest (``top``) or lowest pixel: (columns, rows)."""
    order = np.lexsort((ys if top else -ys, xs))
    cols, first = np.unique(xs[order], return_index=True)
    return cols, ys[order][first]


def _beyond(depth: F32, ends: tuple[I64, I64], step: int, z: float, reach: int) -> I64:
    """Per column, what lies past the blob's edge, going up (``step`` -1) or down (+1) from
    ``ends`` within ``reach`` pixels: the first reading off the blob's surface (depth ``z``)
    is ``FARTHER`` (background) or ``NEARER`` (an occluder); ``SAME`` when the surface goes
    on; ``NO_DEPTH`` when only pixels without depth follow it. Pixels without depth between
    are skipped: the sensor's shadow beside a nearer edge has none."""
    cols, rows = ends
    offsets = np.arange(1, reach + 1) * step
    at = np.clip(rows[:, None] + offsets[None, :], 0, depth.shape[0] - 1)
    values = depth[at, cols[:, None]]
    valid = np.isfinite(values)
    off = valid & (np.abs(values - z) > SURFACE_M)
    index = np.arange(len(cols))
    first = np.argmax(off, axis=1)
    value = values[index, first]
    found = off[index, first]
    kind = np.where(valid.any(axis=1), SAME, NO_DEPTH)
    # the surface going on only until the readings stop is a surface that ends in no depth
    last_valid = reach - 1 - np.argmax(valid[:, ::-1], axis=1)
    kind[~found & valid.any(axis=1) & (last_valid < reach - 1) & ~valid[:, -1]] = NO_DEPTH
    kind[found & (value > z)] = FARTHER
    kind[found & (value < z)] = NEARER
    return np.asarray(kind, np.intp)


def _columns_with_depth(depth: F32) -> tuple[int, int]:
    """The first and last image columns holding a depth reading (the image's when none do)."""
    cols = np.flatnonzero(np.isfinite(depth).any(axis=0))
    return (int(cols[0]), int(cols[-1])) if len(cols) else (0, depth.shape[1] - 1)


def _first_row_with_depth(depth: F32) -> int:
    """The first image row holding a depth reading (0 when none does)."""
    rows = np.flatnonzero(np.isfinite(depth).any(axis=1))
    return int(rows[0]) if len(rows) else 0
