"""The body below a detected face: a depth-restricted flood fill from the face centre."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.frame import Frame

# metres around the face the body may occupy: sideways, above the face centre, below it
REACH_SIDE_M = 0.8
REACH_UP_M = 0.3
REACH_DOWN_M = 2.0


@dataclass(frozen=True)
class BodyMask:
    """A body mask cropped to ``bbox = (x, y, w, h)`` and the median 3-D point of its pixels."""

    crop: geo.Mask
    bbox: tuple[int, int, int, int]
    position: npt.NDArray[np.float64]

    @property
    def pixels(self) -> int:
        """Pixels of the mask."""
        return int(self.crop.sum())


def body_mask(
    frame: Frame,
    seed_xy: tuple[int, int],
    face_z_m: float,
    depth_tol_m: float,
    floor_margin_m: float,
    canny: tuple[float, float],
) -> BodyMask | None:
    """The connected region around the seed of non-edge pixels whose depth is within
    ``depth_tol_m`` of the face's and that stand more than ``floor_margin_m`` above the ground
    plane (when one is found), inside a window a body can reach; None when the seed has none.
    """
    depth = geo.depth_of(frame)
    h, w = depth.shape
    cam = frame.camera
    x, y = seed_xy
    x0 = max(0, int(x - REACH_SIDE_M * cam.fx / face_z_m))
    x1 = min(w, int(x + REACH_SIDE_M * cam.fx / face_z_m) + 1)
    y0 = max(0, int(y - REACH_UP_M * cam.fy / face_z_m))
    y1 = min(h, int(y + REACH_DOWN_M * cam.fy / face_z_m) + 1)
    window = depth[y0:y1, x0:x1]
    with np.errstate(invalid="ignore"):
        region = np.abs(window - np.float32(face_z_m)) <= depth_tol_m
    region &= geo.depth_canny(frame, *canny)[y0:y1, x0:x1] > 0
    plane = geo.ground_plane(frame)
    if plane is not None:
        heights = plane.height_image(frame)[y0:y1, x0:x1]
        with np.errstate(invalid="ignore"):
            region &= heights > floor_margin_m
    _, labels = cv2.connectedComponents(region.view(np.uint8), connectivity=4)
    sx, sy = x - x0, y - y0
    r = 3
    seeds = labels[max(0, sy - r) : sy + r + 1, max(0, sx - r) : sx + r + 1]
    ids, counts = np.unique(seeds[seeds > 0], return_counts=True)
    if len(ids) == 0:
        return None
    crop = labels == ids[np.argmax(counts)]
    ys, xs = np.nonzero(crop)
    step = max(1, len(ys) // 4000)
    pts = geo.pixels_to_points(frame, xs[::step] + x0, ys[::step] + y0)
    bx0, by0 = int(xs.min()), int(ys.min())
    tight = crop[by0 : int(ys.max()) + 1, bx0 : int(xs.max()) + 1]
    bbox = (x0 + bx0, y0 + by0, tight.shape[1], tight.shape[0])
    return BodyMask(tight, bbox, np.median(pts, axis=0))
