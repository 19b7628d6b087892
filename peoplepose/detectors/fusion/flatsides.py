"""Side slices on a flat face: a cupboard or a wall strip cut by a side of the view.

A body's slice at the left or right side of the view (``sides.py``) that reaches a shoulder's
height holds an arm beside a cut torso: a body's relief (the arm hangs before or beside the
torso, both are rounded). A cupboard's face or a strip of wall beside its edge, cut by the
same side and standing on the floor to that height, lies on one vertical plane within the
sensor's depth spread. A lower slice, a leg alone, is not judged: a narrow strip of columns
lies on a plane along the line of sight whatever its shape (a leg in a stride slants away).
Nor is a slice where that spread is as wide as an arm is thick (``sides.LIMB_M``, 0.08 m:
beyond 3.5 m), the relief of an arm before the torso.
"""

from __future__ import annotations

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.domain import attribute_m
from peoplepose.detectors.fusion.groups import Hit
from peoplepose.detectors.fusion.shape import outline
from peoplepose.detectors.fusion.sides import LIMB_M
from peoplepose.detectors.walls import DEPTH_SPREAD_PER_M2
from peoplepose.frame import Frame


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
