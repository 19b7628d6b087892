"""What fusion reports of its tracks: a group's pose with its track, a coasting track's pose."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.groups import Group
from peoplepose.detectors.fusion.tracking import Track
from peoplepose.detectors.poses import fmt
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose


def depth_supports(frame: Frame, track: Track, near_m: float, half_px: int = 4) -> bool:
    """True unless the depth around the track's predicted pixel is all farther than ``near_m``
    from it."""
    pos = track.position
    if pos[2] <= 0:
        return False
    u, v = geo.points_to_pixels(frame, pos[None, :])[0]
    depth = geo.depth_of(frame)[
        max(v - half_px, 0) : v + half_px + 1, max(u - half_px, 0) : u + half_px + 1
    ]
    valid = depth[np.isfinite(depth)]
    return valid.size == 0 or bool((np.abs(valid - pos[2]) <= near_m).any())


def group_pose(name: str, group: Group, confidence: float, track: Track) -> PeoplePose:
    """A group of one frame as detector ``name`` reports it: its best source's crops, its
    sources, spread and track id."""
    best = group.best().pose
    attributes = {"sources": ",".join(group.sources), "track_id": str(track.track_id)}
    if "height_m" in best.attributes:
        attributes["height_m"] = best.attributes["height_m"]
    attributes["detector"] = name
    return PeoplePose(
        position=tuple(group.position()),
        confidence=float(np.clip(confidence, 0.0, 1.0)),
        std_dev=group.spread_m(),
        rgb=best.rgb,
        depth=best.depth,
        user=best.user,
        offset_x=best.offset_x,
        offset_y=best.offset_y,
        attributes=attributes,
    )


def coasted_pose(name: str, track: Track) -> PeoplePose:
    """A confirmed track no source saw this frame, at its predicted position."""
    pos = track.position
    attributes = {"sources": "track", "track_id": str(track.track_id), "detector": name}
    attributes["coasted_s"] = fmt(track.unseen_s)
    return PeoplePose(
        position=(float(pos[0]), float(pos[1]), float(pos[2])),
        confidence=float(np.clip(track.score, 0.0, 1.0)),
        std_dev=float(np.sqrt(np.trace(track.cov[:3, :3]) / 3)),
        attributes=attributes,
    )
