"""Side slices on a flat face: a cupboard or a wall strip cut by a side of the view.

A body's slice at the left or right side of the view (``sides.py``) that reaches a shoulder's
height holds an arm beside a cut torso: a body's relief (the arm hangs before or beside the
torso, both are rounded). A cupboard's face or a strip of wall beside its edge, cut by the
same side and standing on the floor to that height, lies on one vertical plane within the
sensor's depth spread. A lower slice, a leg alone, is not judged: a narrow strip of columns
lies on a plane along the line of sight whatever its shape (a leg in a stride slants away).
Nor is a slice where that spread is as wide as an arm is thick (``sides.LIMB_M``, 0.08 m:
beyond 3.5 m), the relief of an arm before the torso.

A slice can also be a fragment of a surface: noisy depth edges (the spread grows as z^2) cut
pieces out of a wall, the floor or a cupboard's face where it meets the side of the view. A
body's slice ends, away from that side, at its silhouette, with the background or a
neighbour behind it; a fragment's end is an edge within its surface, which goes on past it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.domain import attribute_m
from peoplepose.detectors.fusion.groups import Hit
from peoplepose.detectors.fusion.shape import mask_row_ends, outline
from peoplepose.detectors.fusion.sides import LIMB_M
from peoplepose.detectors.walls import DEPTH_SPREAD_PER_M2
from peoplepose.frame import Frame

EDGE_PX = 3  # past a slice's end: a one-pixel depth edge and fusion's 2-px mask grid
BEYOND_PX = 7  # pixels looked at beyond it: 3-5 cm at 2.5-3.5 m, the surface just past the edge
OWN_PX = 4  # pixels of the slice's own depth at its end


def without_faces(
    frame: Frame, side: list[Hit], plane: geo.GroundPlane, min_frac: float, min_top_m: float
) -> list[Hit]:
    """The side slices without the flat faces (``flat_face``)."""
    return [h for h in side if not flat_face(frame, h, plane, min_frac, min_top_m)]


def flat_face(
    frame: Frame, hit: Hit, plane: geo.GroundPlane, min_frac: float, min_top_m: float
) -> bool:
    """True when a slice topping ``min_top_m`` or more over the floor, near enough that the
    sensor's depth spread is narrower than an arm's relief (``LIMB_M``), has ``min_frac`` of
    its mask points within that spread of one vertical plane (``shape.front_fraction``;
    False for a mask without depth or too few points)."""
    if not attribute_m(hit.pose, "height_m") >= min_top_m:  # NaN: not judged
        return False
    if DEPTH_SPREAD_PER_M2 * float(hit.position[2]) ** 2 >= LIMB_M:
        return False
    shape = outline(hit.pose, frame, plane, front=True)
    return shape is not None and bool(shape.front_frac >= min_frac)  # False for NaN


def without_fragments(frame: Frame, side: list[Hit], view: tuple[int, int, int, int]) -> list[Hit]:
    """The side slices without the fragments of a surface (``surface_fragment``); ``view``:
    the depth in view (x0, y0, x1, y1), whose nearer side a slice is cut by."""
    return [h for h in side if not surface_fragment(frame, h, view)]


def surface_fragment(frame: Frame, hit: Hit, view: tuple[int, int, int, int]) -> bool:
    """True when on more than half of a slice's rows the surface at its inner end (the one
    away from the side of the view it is cut by) goes on past it: the depth ``EDGE_PX`` to
    ``EDGE_PX + BEYOND_PX`` pixels beyond the end is within the sensor's spread of the depth
    in its last ``OWN_PX`` (medians). A body's slice ends at its silhouette, with the
    background or a neighbour behind it; a piece of a wall, the floor or a face that noisy
    depth edges cut out at the side of the view has the same surface beyond its end."""
    share = inner_continuation(frame, hit, view)
    return bool(share > 0.5)  # False for NaN


def inner_continuation(frame: Frame, hit: Hit, view: tuple[int, int, int, int]) -> float:
    """The share of a slice's rows (those with depth at their end and beyond it in the image)
    whose surface goes on past the slice's inner end (``surface_fragment``); NaN when none."""
    pose = hit.pose
    if pose.user is None or pose.mask_pixels == 0:
        return float("nan")
    rows = np.flatnonzero((pose.user != 0).any(axis=1)) + pose.offset_y
    x, _, w, _ = pose.bbox
    left = x - view[0] <= view[2] - (x + w)  # cut by the left side: its inner end is its right
    first, last = mask_row_ends(pose, rows)
    columns = last if left else first
    sign = 1 if left else -1
    depth = geo.depth_of(frame)
    image_w = depth.shape[1]
    inside = columns[:, None] - sign * np.arange(OWN_PX)[None, :]
    beyond = columns[:, None] + sign * np.arange(EDGE_PX, EDGE_PX + BEYOND_PX)[None, :]
    in_image = (beyond >= 0).all(axis=1) & (beyond < image_w).all(axis=1)
    image_rows = rows[in_image, None]
    own = _row_medians(depth[image_rows, np.clip(inside[in_image], 0, image_w - 1)])
    past = _row_medians(depth[image_rows, beyond[in_image]])
    counted = np.isfinite(own)
    if not counted.any():
        return float("nan")
    band = DEPTH_SPREAD_PER_M2 * float(hit.position[2]) ** 2
    goes_on = np.abs(past[counted] - own[counted]) < band  # False where nothing lies beyond
    return float(np.count_nonzero(goes_on)) / int(np.count_nonzero(counted))


def _row_medians(values: npt.NDArray[np.floating]) -> npt.NDArray[np.float64]:
    """Each row's lower median of its finite values (NaN for a row without any)."""
    ordered = np.sort(values.astype(np.float64), axis=1)  # NaN sorts last
    valid = np.count_nonzero(np.isfinite(ordered), axis=1)
    picked = ordered[np.arange(len(ordered)), np.maximum(valid - 1, 0) // 2]
    return np.where(valid > 0, picked, np.nan)
