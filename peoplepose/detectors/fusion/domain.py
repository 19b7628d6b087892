"""Each base detector's domain, judged from the frame: floor in view, distance, whole body."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.stats import percentile
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FrameDomain:
    """What the frame tells about the detectors' domains: the floor, the image, the clamp,
    the camera's height above the floor (NaN without a floor)."""

    floor_found: bool
    floor_frac: float
    width: int
    height: int
    clamp_m: float
    down: F64
    view: tuple[int, int, int, int] = (0, 0, 0, 0)
    camera_m: float = float("nan")

    @classmethod
    def of(cls, frame: Frame, clamp_m: float, plane: geo.GroundPlane | None = None) -> FrameDomain:
        """The frame's domain facts, ``plane`` its floor (None: none seen).

        ``clamp_m`` is tabletop's farthest depth: its blobs near it are cut by the clamp.
        """
        frac = plane.inlier_fraction if plane else 0.0
        down = -np.asarray(plane.normal) if plane else np.array([0.0, 1.0, 0.0])
        cam = frame.camera
        view = depth_view(frame) if frame.depth is not None else (0, 0, cam.width, cam.height)
        height = plane.camera_height_m if plane else float("nan")
        return cls(plane is not None, frac, cam.width, cam.height, clamp_m, down, view, height)

    def floor_weight(self, p: FusionParams) -> float:
        """1 when enough floor is visible for tabletop and ppm, else ``off_floor_weight``."""
        return (
            1.0 if self.floor_found and self.floor_frac >= p.min_floor_frac else p.off_floor_weight
        )

    def tabletop_near_m(self, p: FusionParams) -> float:
        """How far tabletop's blobs are cut cleanly from what stands near them: farther from a
        camera near the floor, which sees a far body against the walls above the furniture."""
        low = self.camera_m < p.low_camera_m
        return max(p.tabletop_near_m, p.low_camera_near_m) if low else p.tabletop_near_m

    def near_weight(self, z: float, p: FusionParams) -> float:
        """1 for a tabletop blob at depth ``z`` within ``tabletop_near_m``, else ``far_weight``."""
        return 1.0 if z <= self.tabletop_near_m(p) else p.far_weight

    def whole_body(self, box: tuple[int, int, int, int], p: FusionParams) -> bool:
        """True when a body box (x, y, w, h) does not touch the top or bottom of the depth."""
        return box[3] > 0 and not self.cut_top(box, p) and not self.cut_bottom(box, p)

    def cut_side(self, box: tuple[int, int, int, int], p: FusionParams) -> bool:
        """True when a box reaches the left or right edge of the depth in view."""
        x, _, w, _ = box
        x0, _, x1, _ = self.view
        return w > 0 and (x <= x0 + p.border_px or x + w >= x1 - p.border_px)

    def cut_top(self, box: tuple[int, int, int, int], p: FusionParams) -> bool:
        """True when a box reaches the top edge of the depth in view."""
        _, y, _, h = box
        return h > 0 and y <= self.view[1] + p.border_px

    def cut_bottom(self, box: tuple[int, int, int, int], p: FusionParams) -> bool:
        """True when a box reaches the bottom edge of the depth in view."""
        _, y, _, h = box
        return h > 0 and y + h >= self.view[3] - p.border_px


def depth_view(frame: Frame, step: int = 4) -> tuple[int, int, int, int]:
    """The part of the image with depth, (x0, y0, x1, y1): a sensor leaves bands without any
    (a Kinect's leftmost columns), and a body reaching such a band is cut by it."""
    valid = np.isfinite(geo.depth_of(frame)[::step, ::step])
    cols, rows = np.flatnonzero(valid.any(0)), np.flatnonzero(valid.any(1))
    h, w = frame.shape
    if cols.size == 0:
        return 0, 0, w, h
    x0, x1 = int(cols[0]) * step, min(int(cols[-1]) * step + step, w)
    return x0, int(rows[0]) * step, x1, min(int(rows[-1]) * step + step, h)


def attribute_m(pose: PeoplePose, key: str) -> float:
    """A detection's size attribute in metres (``width_m``, ``height_m``...), NaN when it has
    none or it is not a number."""
    try:
        return float(pose.attributes.get(key, "nan"))
    except ValueError:
        return math.nan


def human_blob(pose: PeoplePose, domain: FrameDomain, p: FusionParams) -> bool:
    """True when a depth blob's box (its width/height/thickness attributes) is human-sized.

    Its width is the wider of its two floor extents (a person seen side-on shows its depth,
    not its shoulders). A blob cut by the left or right edge of the depth in view is only
    part of its person: no width minimum; one cut by the top edge has its head out of view,
    so its top is only a lower bound: no height minimum.
    """
    width, height, thickness = (
        attribute_m(pose, k) for k in ("width_m", "height_m", "thickness_m")
    )
    if math.isnan(width) or math.isnan(height) or math.isnan(thickness):
        return False
    box = pose.bbox
    width = max(width, thickness)
    if domain.cut_side(box, p):
        width = max(width, p.min_width_m)
    if domain.cut_top(box, p):
        height = max(height, p.min_height_m)
    return p.human_sized(width, height, thickness)


NEAREST_Q = 2.0
"""The percentile of a blob's depths that is its nearest reading (flying pixels aside)."""
TIE_M = 1e-3
"""Readings this close to the near limit leave :func:`cut_near` to the exact percentile."""


def _readings(pose: PeoplePose) -> npt.NDArray[np.float32] | None:
    """A detection's depth readings under its mask; None without a mask or depth crop."""
    if pose.user is None or pose.depth is None or pose.user.shape != pose.depth.shape:
        return None
    depth: npt.NDArray[np.float32] = pose.depth[
        (pose.user > 0) & np.isfinite(pose.depth) & (pose.depth > 0)
    ]
    return depth


def _crop_beyond(pose: PeoplePose, limit: float) -> bool:
    """True when every reading of a detection's depth crop (under its mask or not) is beyond
    ``limit`` (metres > 0): the crop's least depth, NaN ignored (NaN for one without any, and
    False), in one pass where picking the mask's readings takes several."""
    crop = pose.depth
    if crop is None or crop.size == 0:
        return False
    return bool(np.fmin.reduce(crop, axis=None) > limit)


def nearest_m(pose: PeoplePose) -> float:
    """Depth of a detection's nearest mask pixels (2nd percentile), metres; infinite when its
    mask or depth crop is missing or has no reading."""
    depth = _readings(pose)
    if depth is None or not depth.size:
        return float("inf")
    return float(np.percentile(depth, NEAREST_Q))


def cut_near(pose: PeoplePose, p: FusionParams) -> bool:
    """True when a depth blob reaches the sensor's nearest reading (``near_range_m``): it goes
    on nearer, where the sensor sees nothing (an armrest or a sideboard by the camera), so
    neither its size nor its shape is known.

    ``nearest_m(pose) <= limit``, mostly without sorting: the percentile interpolates between
    the readings of rank ``floor`` and ``floor + 1`` of its index (numpy's rounding may move
    that index by one), so counting the readings clear of the limit (by ``TIE_M``, far more
    than rounding) decides unless one of those ranks is that close to it.
    """
    limit = p.near_range_m + p.near_cut_m
    if _crop_beyond(pose, limit + TIE_M):
        return False  # no reading of the mask is within the limit either: as counted below
    depth = _readings(pose)
    if depth is None or not depth.size:
        return False
    rank = math.floor((depth.size - 1) * (NEAREST_Q / 100))
    if np.count_nonzero(depth <= limit + TIE_M) <= max(rank - 1, 0):  # all ranks beyond it
        return False
    if np.count_nonzero(depth < limit - TIE_M) > rank + 2:  # all ranks within it
        return True
    return nearest_m(pose) <= limit


def domain_weight(
    source: str, pose: PeoplePose, domain: FrameDomain, p: FusionParams, person: bool = False
) -> float:
    """How much ``source`` is in its domain for this detection, 0..1; ``person``: the blob
    has a person's outline (shape.py), a finer check than its box's size."""
    z = pose.position[2]
    near_cut = source in ("tabletop", "ppm") or (source == "side" and p.side_near_cut)
    if near_cut and cut_near(pose, p):
        return 0.0
    if source == "tabletop":
        if z > domain.clamp_m - p.clamp_margin_m:
            return 0.0
        shape = 1.0 if person or human_blob(pose, domain, p) else p.shape_weight
        return domain.floor_weight(p) * domain.near_weight(z, p) * shape
    if source == "side":  # tabletop's pieces: cleanly cut from the background as near
        near = 1.0 if p.side_far_slices else domain.near_weight(z, p)
        return domain.floor_weight(p) * near
    if source in ("ppm", "seated"):
        return domain.floor_weight(p)
    if source == "face":
        return 1.0 if z <= p.face_max_depth_m else 0.0
    if source == "hog":
        return 1.0 if domain.whole_body(pose.bbox, p) else 0.5
    return 1.0


def silence_weight(
    source: str, box: tuple[int, int, int, int], z: float, domain: FrameDomain, p: FusionParams
) -> float:
    """How much ``source``'s silence on a person at depth ``z`` with body ``box`` counts, 0..1."""
    if source in ("tabletop", "ppm"):
        return domain.floor_weight(p) if domain.floor_found else 0.0
    if source == "hog":
        return 1.0 if domain.whole_body(box, p) else 0.0
    if source == "face":
        return 1.0 if z <= p.face_max_depth_m else 0.0
    return 1.0


def lowest_m(pose: PeoplePose, frame: Frame, plane: geo.GroundPlane, samples: int = 500) -> float:
    """Height above the floor of a detection's lowest mask pixels (2nd percentile), metres;
    infinite when its mask has no depth."""
    if pose.user is None or pose.mask_pixels == 0:
        return float("inf")
    flat = geo.mask_indices(pose.user)
    ys, xs = geo.index_pixels(flat[:: max(1, len(flat) // samples)], pose.user.shape[1])
    points = geo.pixels_to_points(frame, xs + pose.offset_x, ys + pose.offset_y)
    heights = plane.heights(points[np.isfinite(points[:, 2])])
    return percentile(heights, 2.0) if len(heights) else float("inf")


def covers(pose: PeoplePose, frame: Frame, position: npt.ArrayLike) -> bool:
    """True when the 3-D ``position`` projects onto a pixel of the detection's mask."""
    if pose.user is None or pose.mask_pixels == 0:
        return False
    u, v = geo.points_to_pixels(frame, np.asarray(position, np.float64)[None, :])[0]
    row, col = v - pose.offset_y, u - pose.offset_x
    h, w = pose.user.shape
    return bool(0 <= row < h and 0 <= col < w and pose.user[row, col] > 0)
