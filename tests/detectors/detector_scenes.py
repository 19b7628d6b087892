"""Frames for the detector tests: a synthetic scene with exact truth, real UC3M frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from peoplepose.frame import CameraModel, Frame
from peoplepose.io.uc3m import read_frame, to_frame

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "uc3m"
PERSON = (0.3, 3.0, 0.5, 1.7, 0.3)  # centre x, front z, width, height, thickness (metres)
CAMERA_HEIGHT = 1.0


def box_scene(person: bool = True, floor: bool = True, wall_z: float = 8.0) -> Frame:
    """A camera 1 m above a flat floor, a wall, and a box-shaped person (exact depth)."""
    camera = CameraModel.kinect_default(320, 240)
    ray_x, ray_y = camera.rays
    depth = np.full(ray_x.shape, wall_z, np.float32)
    if floor:
        with np.errstate(divide="ignore"):
            z_floor = np.where(ray_y > 0, CAMERA_HEIGHT / np.maximum(ray_y, 1e-9), np.inf)
        depth = np.minimum(depth, z_floor).astype(np.float32)
    labels = np.zeros(ray_x.shape, np.uint8)
    if person:
        cx, zf, w, h, _ = PERSON
        x, y = ray_x * zf, ray_y * zf
        hit = (np.abs(x - cx) <= w / 2) & (y <= CAMERA_HEIGHT) & (y >= CAMERA_HEIGHT - h)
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
    """A real UC3M frame."""
    return to_frame(read_frame(DATA / folder, name))


def mask_centre(frame: Frame, user_id: int = 1) -> np.ndarray:
    """The median 3-D point of a label id's pixels with depth (the scoring's truth)."""
    assert frame.labels is not None
    pts = frame.points()[frame.labels == user_id]
    pts = pts[np.isfinite(pts[:, 2])]
    centre: np.ndarray = np.median(pts, axis=0)
    return centre
