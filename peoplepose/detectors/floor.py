"""The floor a detector holds over one recording: from tf, fitted, carried, or none.

A camera rarely moves against the floor quickly, so a good fit is carried from frame to
frame while it still fits: enough of the points it explained are still on it and no floor
shows up below it. When it stops fitting (the camera moved, tilted, or the fit was a desk
top all along) the floor is fitted again; when no fit is found but nothing contradicts the
carried floor (people or furniture hide it, the depth has holes), the carried one stays.
Where the recording's tf gives the camera's pose (``Frame.tf_floor``) and the tracker is told
to use it, that floor is the frame's, whatever was carried. The floor each frame got says how
it was obtained: ``tf``, ``fitted``, ``carried`` or ``none``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from peoplepose.detectors.cache import cache_of
from peoplepose.detectors.ground import (
    FloorSettings,
    GroundPlane,
    ground_plane,
    lower_points,
)
from peoplepose.detectors.params import param
from peoplepose.detectors.poses import missing_stream, unavailable
from peoplepose.detectors.ransac import BELOW_SIGMAS
from peoplepose.frame import FloorPlane, Frame
from peoplepose.people import PeoplePose, PeoplePoseList

TF = "tf"
FITTED = "fitted"
CARRIED = "carried"
NONE = "none"
KEEP_FRAC = 0.5  # a carried floor still explaining half the points it did fits (people and
# furniture moving in front of it hide less than half of it in a frame)


@dataclass(frozen=True)
class Floor:
    """A frame's floor and how it was obtained (``tf``, ``fitted``, ``carried`` or ``none``)."""

    plane: GroundPlane | None
    source: str

    def or_camera_axes(self, camera_height_m: float) -> GroundPlane:
        """The plane, or the camera-axes fallback at ``camera_height_m`` when there is none."""
        return self.plane or GroundPlane.camera_axes(camera_height_m)


class FloorTracker:
    """The floor over the frames of one recording (in order); ``reset()`` starts a new one."""

    def __init__(
        self, settings: FloorSettings | None = None, hold: bool = True, from_tf: bool = False
    ) -> None:
        self.settings = settings or FloorSettings()
        self.hold = hold
        self.from_tf = from_tf
        self._plane: GroundPlane | None = None

    def reset(self) -> None:
        """Forget the carried floor."""
        self._plane = None

    def floor(self, frame: Frame) -> Floor:
        """This frame's floor: with ``from_tf``, the frame's floor from tf where it has one; else
        the one already settled for it with these settings (by another detector holding a floor
        on the same frame), the carried one while it fits, else a new fit; without ``hold``, the
        frame's own fit (outputs then never depend on earlier frames)."""
        if self.from_tf and frame.tf_floor is not None:
            floor = Floor(self._tf_plane(frame, frame.tf_floor), TF)
            self._plane = floor.plane
            return floor
        if not self.hold:
            plane = ground_plane(frame, self.settings)
            return Floor(plane, NONE if plane is None else FITTED)
        settled = cache_of(frame).floors
        if self.settings in settled:
            floor = settled[self.settings]
        else:
            floor = self._decide(frame)
            settled[self.settings] = floor
        self._plane = floor.plane
        return floor

    def _decide(self, frame: Frame) -> Floor:
        carried = self._plane
        fits = None if carried is None else self._fits(frame, carried)
        if carried is not None and fits is True:
            return Floor(carried, CARRIED)
        fitted = ground_plane(frame, self.settings)
        if fitted is not None:
            return Floor(fitted, FITTED)
        if carried is not None and fits is None:
            return Floor(carried, CARRIED)
        return Floor(None, NONE)

    def _tf_plane(self, frame: Frame, tf: FloorPlane) -> GroundPlane:
        """The floor from tf, with the share of the lower image on it as its inliers (counted
        once per frame and settings, whatever the number of detectors taking it)."""
        s = self.settings
        counted = cache_of(frame).tf_planes
        if s not in counted:
            plane = GroundPlane(tf.normal, tf.offset_m, 0, 0.0)
            pts, total = lower_points(frame, s.lower_frac, s.step)
            inliers = int(np.count_nonzero(np.abs(plane.heights(pts)) < s.distance_m))
            counted[s] = GroundPlane(tf.normal, tf.offset_m, inliers, inliers / max(total, 1))
        return counted[s]

    def _fits(self, frame: Frame, plane: GroundPlane) -> bool | None:
        """True when ``plane`` still fits the frame, False when the frame contradicts it (a
        floor's worth of points below it), None when the frame shows too little to tell."""
        s = self.settings
        pts, total = lower_points(frame, s.lower_frac, s.step)
        heights = plane.heights(pts)
        if np.count_nonzero(heights < -BELOW_SIGMAS * s.distance_m) >= s.min_inlier_frac * total:
            return False
        support = np.count_nonzero(np.abs(heights) < s.distance_m) / max(total, 1)
        if support >= KEEP_FRAC * plane.inlier_fraction and support >= s.min_inlier_frac:
            return True
        return None


def plane_distance_param() -> Any:
    """The ``plane_distance_m`` parameter of a floor-holding detector."""
    return param(0.05, "RANSAC inlier distance of the ground plane", 0.005, 0.5)


def fallback_height_param() -> Any:
    """The ``fallback_camera_height_m`` parameter of a floor-holding detector."""
    return param(1.0, "floor below the camera when none is seen", 0, 5)


def floor_from_tf_param() -> Any:
    """The ``floor_from_tf`` parameter of a floor-holding detector (off, as the papers)."""
    return param(
        False,
        "take the floor from the recording's tf (the camera's pose chained to base_footprint,"
        " odom, map or base_link) where it has one; off: the floor is fitted, as the paper",
    )


def hold_floor_param() -> Any:
    """The ``hold_floor`` parameter of a floor-holding detector (off, as the papers)."""
    return param(
        False, "carry the floor over a recording's frames; off: a fit per frame, as the paper"
    )


class FloorHoldingDetector(ABC):
    """Base of the depth detectors that find people on a floor they hold over a recording's
    frames (their parameters declare it with the ``*_param()`` fields above)."""

    name: str
    requires = frozenset({"depth"})

    def __init__(
        self,
        settings: FloorSettings,
        hold: bool,
        fallback_camera_height_m: float,
        from_tf: bool = False,
    ) -> None:
        self.floors = FloorTracker(settings, hold, from_tf)
        self.fallback_camera_height_m = fallback_camera_height_m

    def reset(self) -> None:
        """Start a new recording: forget the carried floor."""
        self.floors.reset()

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The people on the frame's floor, the list saying how that floor was obtained."""
        if missing_stream(frame, self.requires):
            return unavailable(self.name, frame)
        floor = self.frame_floor(frame)
        out = PeoplePoseList(
            self.name, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id, floor=floor.source
        )
        out.poses += self.people_on(frame, floor.or_camera_axes(self.fallback_camera_height_m))
        return out

    @abstractmethod
    def people_on(self, frame: Frame, plane: GroundPlane) -> list[PeoplePose]:
        """The people of a frame that has the streams in ``requires``, found on ``plane`` (the
        frame's floor, or the camera-axes fallback when it has none)."""

    def frame_floor(self, frame: Frame) -> Floor:
        """This frame's floor (from tf, fitted, carried or none) and how it was obtained."""
        return self.floors.floor(frame)

    def floor(self, frame: Frame) -> GroundPlane:
        """The frame's ground plane (from tf, fitted or carried), or the camera-axes fallback."""
        return self.frame_floor(frame).or_camera_axes(self.fallback_camera_height_m)
