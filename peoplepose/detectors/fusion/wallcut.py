"""A person standing against a wall, as ppm cuts them from it and tabletop cannot.

A body standing a few centimetres before a wall 3-6 m away is nearer than the wall by less
than the depth edges tabletop cuts its blobs at resolve there (the sensor's spread,
``walls.DEPTH_SPREAD_PER_M2`` x z^2: 0.06 m at 3 m, 0.23 m at 6 m), so tabletop's blob is the
wall's and it reports nobody; ppm cuts the body from the wall (``cut_walls``) and accepts it
on a head-and-shoulders profile only.
"""

from __future__ import annotations

from peoplepose.detectors.fusion.domain import attribute_m
from peoplepose.detectors.fusion.groups import Group
from peoplepose.detectors.fusion.outlines import profiled_hits
from peoplepose.detectors.profile import PROFILE_CHECKED


def standing_wall_cut(group: Group, min_top_m: float) -> bool:
    """True when one of the group's ppm hits was cut from a wall and accepted on a head and
    both shoulders (its ``profile``) with its top at a standing head's height, ``min_top_m``
    or more over the floor (a strip of wall cut lower has no standing person's height)."""
    return any(
        attribute_m(h.pose, "height_m") >= min_top_m for h in profiled_hits(group, PROFILE_CHECKED)
    )
