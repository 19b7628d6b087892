"""What a scene builder produces: the camera's pose over the floor and the recording's layout."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from peoplepose.frame import KINECT_FX
from peoplepose.synth.bodies import PersonSpec
from peoplepose.synth.meshes import F64, Soup


@dataclass(frozen=True)
class CameraPose:
    """The camera's height above the floor (m), its pitch (radians, up positive) and its roll
    (radians about the optical axis, 0 = level; the presets are all level)."""

    height_m: float
    pitch_rad: float
    roll_rad: float = 0.0

    def world_to_camera(self) -> tuple[F64, F64]:
        """(R, t) with ``p_camera = R @ p_world + t``, camera optical axes x right, y down."""
        p = self.pitch_rad
        axes = np.array(
            [[1.0, 0.0, 0.0], [0.0, np.sin(p), -np.cos(p)], [0.0, np.cos(p), np.sin(p)]]
        )
        if self.roll_rad != 0.0:
            c, s = np.cos(self.roll_rad), np.sin(self.roll_rad)
            axes = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ axes
        centre = np.array([0.0, 0.0, self.height_m])
        return axes, -axes @ centre


CAMERAS: Mapping[str, CameraPose] = MappingProxyType(
    {
        "level": CameraPose(1.2, 0.0),
        "low_up": CameraPose(0.3, np.radians(15.0)),
        "high_down": CameraPose(1.6, np.radians(-15.0)),
    }
)


@dataclass(frozen=True)
class Layout:
    """Everything that does not change during a recording, plus the people's specs.

    ``focal_px`` is the sensor's focal length at 640x480 (a Kinect v1's 525 px by default).
    ``visible_truth`` (the scene families) puts each true person at the median 3-D point of
    their labelled pixels with depth, keeps only people with depth readings in the truth and
    the labels, and tags the truth (see ``peoplepose.synth.truth``); the presets keep the
    centre of the whole body's 3-D box.
    """

    static: Soup
    people: tuple[PersonSpec, ...]
    camera: CameraPose
    focal_px: float = KINECT_FX
    visible_truth: bool = False
