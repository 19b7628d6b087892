"""Cameras of the scene families: the depth sensor and its pose, drawn per recording.

Height, pitch and roll are drawn once per recording and held over its frames (a camera on a
robot or a tripod rarely moves against the floor within a recording).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peoplepose.frame import KINECT_FX
from peoplepose.synth.layout import CameraPose

HEIGHT_RANGE_M = (0.3, 2.8)  # a small robot's base camera up to a camera on the ceiling
PITCH_RANGE_DEG = (-45.0, 10.0)  # steeply down from high up .. slightly up from a low robot
ROLL_MAX_DEG = 5.0  # a mounting that is not quite level
AIM_HEIGHT_M = 0.9  # about the middle of a standing adult body (half of 1.5-1.95 m)
AIM_DISTANCE_M = (2.0, 5.0)  # where the camera is meant to look at people
AIM_SPREAD_DEG = 10.0  # the aim point stays well inside the 24.6 deg vertical half-view
XTION_FX = 570.3  # an Asus Xtion / PrimeSense Carmine depth camera at 640x480 (OpenNI default)


@dataclass(frozen=True)
class Sensor:
    """A depth camera model: its name and focal length at 640x480 (pixels)."""

    name: str
    focal_px: float


SENSORS = (Sensor("kinect", KINECT_FX), Sensor("xtion", XTION_FX))


def draw_camera(rng: np.random.Generator) -> CameraPose:
    """A camera pose: height in 0.3-2.8 m, roll up to 5 deg, and a pitch in -45..+10 deg
    aimed (give or take 10 deg) at the middle of a body 2-5 m away, so people are in view."""
    height = float(rng.uniform(*HEIGHT_RANGE_M))
    distance = float(rng.uniform(*AIM_DISTANCE_M))
    aim = math.degrees(math.atan2(AIM_HEIGHT_M - height, distance))
    pitch = float(np.clip(aim + rng.uniform(-AIM_SPREAD_DEG, AIM_SPREAD_DEG), *PITCH_RANGE_DEG))
    roll = float(rng.uniform(-ROLL_MAX_DEG, ROLL_MAX_DEG))
    return CameraPose(height, math.radians(pitch), math.radians(roll))


def draw_sensor(rng: np.random.Generator) -> Sensor:
    """A Kinect v1 or an Xtion, with equal chance."""
    return SENSORS[int(rng.integers(len(SENSORS)))]
