"""Frames for the detector tests: a synthetic scene with exact truth, real UC3M frames."""

from __future__ import annotations

import numpy as np
from shared_data import shared_data_dir

from peoplepose.frame import CameraModel, Frame
from peoplepose.io.importers.uc3m import read_frame, to_frame

PERSON = (0.3, 3.0, 0.5, 1.7, 0.3)  # centre x, front z, width, height, thickness (metres)
CAMERA_HEIGHT = 1.0


def box_scene(
    person: bool = True,
    floor: bool = True,
    wall_z: float = 8.0,
    ceiling_m: float | None = None,
    lift_m: float = 0.0,
    front_z: float = PERSON[1],
) -> Frame:
    """A camera 1 m above a flat floor, a wall, and a box-shaped person (exact depth).

    ``ceiling_m``: a ceiling that high above the floor; ``lift_m``: the box hangs that high
    above the floor (a coat, not a person); ``front_z``: the box's distance.
    """
    camera = CameraModel.kinect_default(320, 240)
    ray_x, ray_y = camera.rays
    depth = np.full(ray_x.shape, wall_z, np.float32)
    with np.errstate(divide="ignore"):
        if floor:
            z_floor = np.where(ray_y > 0, CAMERA_HEIGHT / np.maximum(ray_y, 1e-9), np.inf)
            depth = np.minimum(depth, z_floor).astype(np.float32)
        if ceiling_m is not None:
            above = ceiling_m - CAMERA_HEIGHT
            z_ceiling = np.where(ray_y < 0, above / np.maximum(-ray_y, 1e-9), np.inf)
            depth = np.minimum(depth, z_ceiling).astype(np.float32)
    labels = np.zeros(ray_x.shape, np.uint8)
    if person:
        cx, _, w, h, _ = PERSON
        zf = front_z
        x, y = ray_x * zf, ray_y * zf
        hit = (np.abs(x - cx) <= w / 2) & (y <= CAMERA_HEIGHT - lift_m)
        hit &= y >= CAMERA_HEIGHT - h
        hit &= depth > zf
        depth[hit] = zf
        labels[hit] = 1
    rgb = np.full((*ray_x.shape, 3), 90, np.uint8)
    return Frame(rgb=rgb, depth=depth, camera=camera, labels=labels, frame_id="box")


def person_truth() -> np.ndarray:
    """Centre of the box person's visible front face."""
    cx, zf, _, h, _ = PERSON
    return np.array([cx, CAMERA_HEIGHT - h / 2, zf])


def real(folder: str, name: str) -> Frame:
    """A real UC3M frame from ../shared/data/uc3m/<folder> (skips the test without it)."""
    return to_frame(read_frame(shared_data_dir() / "uc3m" / folder, name))


def mask_centre(frame: Frame, user_id: int = 1) -> np.ndarray:
    """The median 3-D point of a label id's pixels with depth (the scoring's truth)."""
    assert frame.labels is not None
    pts = frame.points()[frame.labels == user_id]
    pts = pts[np.isfinite(pts[:, 2])]
    centre: np.ndarray = np.median(pts, axis=0)
    return centre
