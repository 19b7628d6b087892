"""hog: Dalal-Triggs HOG people in the colour image, checked with depth."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.hog.scan import Band, StandingPrior, level_scales, scan, standing_bands
from peoplepose.detectors.humans import BodyBoxParams, body_limit, dims_text
from peoplepose.detectors.params import param
from peoplepose.detectors.poses import (
    Box,
    BoxConfirmingDetector,
    fmt,
    pose_from_mask,
)
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

MAX_CLUSTER_POINTS = 1500
DEPTH_STEP = 4


@dataclass(frozen=True)
class HogParams(BodyBoxParams):
    """Parameters of the HOG detector (paper values as defaults; resize chosen on real data)."""

    resize: float = param(
        0.8, "factor the image is resized by before HOG (original: 0.4)", 0.1, 2.0
    )
    scale: float = param(1.05, "HOG pyramid scale step", 1.01, 2.0)
    win_stride_px: int = param(8, "HOG window stride in the resized image", 1, 64)
    hit_threshold: float = param(0.0, "SVM score a window needs", -10.0, 10.0)
    standing_rows: bool = param(
        True, "scan each pyramid level only where a person on the floor plane can stand"
    )
    min_person_m: float = param(1.0, "standing_rows: shortest person searched", 0.3, 3.0)
    max_person_m: float = param(2.1, "standing_rows: tallest person searched", 0.3, 3.0)
    row_slack_frac: float = param(0.2, "standing_rows: slack of the rows (window heights)", 0, 2)
    exact_pyramid: bool = param(
        True, "scale the pyramid with OpenCV's bit-exact bilinear (False: the faster SIMD one)"
    )
    cluster_m: float = param(0.10, "Euclidean clustering distance of the box's points", 0.01, 1.0)
    human_size: bool = param(True, "require the biggest cluster to have human dimensions")
    min_height_m: float = body_limit(0.5, "human-size check: shortest cluster (vertical extent)")
    max_height_m: float = body_limit(2.3, "human-size check: tallest cluster")
    max_thickness_m: float = body_limit(1.2, "human-size check: thickest cluster")

    def standing_prior(self) -> StandingPrior:
        """Who ``standing_rows`` looks for: heights and the slack of the rows."""
        return StandingPrior(self.min_person_m, self.max_person_m, self.row_slack_frac)


@cache
def people_hog() -> cv2.HOGDescriptor:
    """OpenCV's default 64x128 people HOG with its linear SVM (built once)."""
    hog = cv2.HOGDescriptor()
    svm = cv2.HOGDescriptor_getDefaultPeopleDetector()  # type: ignore[attr-defined]
    hog.setSVMDetector(svm)
    return hog


class HogDetector(BoxConfirmingDetector):
    """HOG windows on a resized image (each pyramid level on the rows where someone standing on
    the floor can be); the biggest 3-D cluster in each window is the person."""

    name = "hog"
    requires = frozenset({"rgb", "depth"})

    def __init__(self, params: HogParams | None = None) -> None:
        self.params = params or HogParams()
        self._hog = people_hog()

    def image_boxes(self, frame: Frame) -> list[tuple[Box, float]]:
        """The HOG windows (x, y, w, h in the full image, clipped to it) and their SVM scores."""
        assert frame.rgb is not None
        p = self.params
        h, w = frame.shape
        size = (max(64, round(w * p.resize)), max(128, round(h * p.resize)))
        small = cv2.resize(frame.rgb, size, interpolation=cv2.INTER_AREA)
        bands = self._bands(frame, size)
        boxes, weights = scan(
            self._hog, small, p.scale, p.win_stride_px, p.hit_threshold, bands, p.exact_pyramid
        )
        sx, sy = w / size[0], h / size[1]
        windows = []
        for (bx, by, bw, bh), weight in zip(boxes, np.ravel(weights), strict=True):
            x0, y0 = max(0, int(bx * sx)), max(0, int(by * sy))
            x1, y1 = min(w, int((bx + bw) * sx)), min(h, int((by + bh) * sy))
            windows.append(((x0, y0, x1 - x0, y1 - y0), float(weight)))
        return windows

    def _bands(self, frame: Frame, size: tuple[int, int]) -> list[Band | None] | None:
        """The rows of each pyramid level a standing person can take (None: scan everything,
        when standing_rows is off, no floor is seen or the frame has no depth)."""
        p = self.params
        plane = geo.ground_plane(frame) if p.standing_rows else None
        if plane is None:
            return None
        depth = geo.depth_of(frame)[::DEPTH_STEP, ::DEPTH_STEP]
        finite = depth[np.isfinite(depth)]
        if len(finite) == 0:
            return None
        prior = p.standing_prior()
        cam = frame.camera
        scales = level_scales(size, p.scale)
        span = (float(finite.min()), float(finite.max()))
        return standing_bands(plane, cam.fy, cam.cy, size[1] / frame.shape[0], scales, span, prior)

    def confirm(self, frame: Frame, box: Box, weight: float) -> PeoplePose | None:
        """The biggest 3-D cluster in the window, when it is human-sized (``human_size``)."""
        p = self.params
        x0, y0, x1, y1 = box[0], box[1], box[0] + box[2], box[1] + box[3]
        box_px = (x1 - x0) * (y1 - y0)
        step = max(1, int(np.ceil(np.sqrt(box_px / (4 * MAX_CLUSTER_POINTS)))))
        xs, ys = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
        pts = geo.pixels_to_points(frame, xs.ravel(), ys.ravel())
        valid = np.isfinite(pts[:, 2])
        if valid.sum() < 10:
            return None
        plane = geo.ground_plane(frame)
        floor = plane or geo.GroundPlane.camera_axes(1.0)
        if plane is not None:
            valid &= floor.heights(np.nan_to_num(pts)) > 0.05
        idx = np.flatnonzero(valid)
        if len(idx) < 10:
            return None
        clusters = geo.euclidean_clusters(pts[idx], p.cluster_m)
        biggest = idx[clusters == np.bincount(clusters).argmax()]
        cpts = pts[biggest]
        dims, top = geo.box_dims(cpts, floor)
        if p.human_size and not p.human_sized(float(dims[0]), float(dims[1]), float(dims[2])):
            return None
        small = np.zeros(xs.shape, np.uint8)
        small.flat[biggest] = 1
        grown = cv2.resize(
            small, (xs.shape[1] * step, xs.shape[0] * step), interpolation=cv2.INTER_NEAREST
        )
        crop = np.asarray(grown)[: y1 - y0, : x1 - x0] > 0
        crop &= np.isfinite(geo.depth_of(frame)[y0:y1, x0:x1])
        attributes = {"hog_box": f"{x0},{y0},{x1 - x0},{y1 - y0}"} | dims_text(dims)
        if plane is not None:
            attributes["height_m"] = fmt(top)
        confidence = 1.0 / (1.0 + np.exp(-weight))
        return pose_from_mask(
            frame,
            crop,
            cpts.mean(axis=0),
            float(confidence),
            attributes,
            (x0, y0, x1 - x0, y1 - y0),
        )
