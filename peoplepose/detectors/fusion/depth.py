"""Fusion's one depth pass: the depth detectors on a sub-sampled depth image, sharing its plane.

tabletop and ppm run on every ``step``-th pixel of the depth (a ``step`` x ``step`` smaller
frame with the camera model scaled to match), so the masks, components and reprojections
cost ``step**2`` times less. Their detections are then scaled back to the full image (boxes
and masks). Two things are computed once on the full frame and handed down: the floor (a
plane is scale-free) and the depth edges. Canny on the sub-sampled depth would find other,
thicker edges (the gradient per pixel doubles) and cut blobs short, so the full-resolution
non-edge area is min-pooled instead: a small pixel is free only when its whole ``step`` x
``step`` block is, so even one-pixel edges stay barriers.
"""

from __future__ import annotations

import cv2
import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.cache import cache_of
from peoplepose.frame import CameraModel, Frame
from peoplepose.people import PeoplePose, PeoplePoseList


def subsampled(frame: Frame, step: int) -> Frame:
    """The frame's depth on every ``step``-th pixel (no colour), camera model scaled to match."""
    if step == 1:
        return frame
    assert frame.depth is not None
    depth = np.ascontiguousarray(frame.depth[::step, ::step])
    cam = frame.camera
    h, w = depth.shape
    camera = CameraModel(cam.fx / step, cam.fy / step, cam.cx / step, cam.cy / step, w, h)
    return Frame(
        rgb=None,
        depth=depth,
        camera=camera,
        stamp_ns=frame.stamp_ns,
        frame_id=frame.frame_id,
        index=frame.index,
        tf_floor=frame.tf_floor,
    )


def share_depth_work(frame: Frame, small: Frame, step: int, canny: tuple[float, float]) -> None:
    """Hand the floors fitted on the full frame and its depth edges (``canny`` thresholds,
    min-pooled over ``step`` x ``step`` blocks) to the small frame."""
    if small is frame:
        return
    full, part = cache_of(frame), cache_of(small)
    for settings, plane in full.planes.items():
        part.planes.setdefault(settings, plane)
    for settings, floor in full.floors.items():
        part.floors.setdefault(settings, floor)
    free = geo.depth_canny(frame, *canny)
    pooled = cv2.erode(free, np.ones((step, step), np.uint8), anchor=(0, 0))
    h, w = small.shape
    part.free[canny] = np.ascontiguousarray(pooled[::step, ::step][:h, :w])


def full_size(found: PeoplePoseList, frame: Frame, step: int) -> PeoplePoseList:
    """Detections of the small frame with their boxes, masks and crops in the full image."""
    if step == 1:
        return found
    h, w = frame.shape
    poses = []
    for pose in found.poses:
        x, y, bw, bh = pose.bbox
        x0, y0 = x * step, y * step
        x1, y1 = min((x + bw) * step, w), min((y + bh) * step, h)
        user = None
        if pose.user is not None and pose.user.size > 0:
            big = cv2.resize(pose.user, (bw * step, bh * step), interpolation=cv2.INTER_NEAREST)
            user = np.ascontiguousarray(big[: y1 - y0, : x1 - x0], dtype=np.uint8)
        poses.append(
            PeoplePose(
                position=pose.position,
                confidence=pose.confidence,
                rgb=None if frame.rgb is None else frame.rgb[y0:y1, x0:x1],
                depth=None if frame.depth is None else frame.depth[y0:y1, x0:x1],
                user=user,
                offset_x=x0,
                offset_y=y0,
                attributes=dict(pose.attributes),
            )
        )
    return PeoplePoseList(
        found.method,
        poses,
        available=found.available,
        stamp_ns=found.stamp_ns,
        frame_id=found.frame_id,
        floor=found.floor,
    )
