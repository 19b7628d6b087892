"""face: Viola-Jones frontal faces in the colour image, checked with depth."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.face.body import body_mask
from peoplepose.detectors.face.roi import face_bands
from peoplepose.detectors.params import Params, param
from peoplepose.detectors.poses import (
    Box,
    BoxConfirmingDetector,
    fmt,
    pose_from_mask,
)
from peoplepose.errors import DetectorError
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose

# bands of cascade window sides (scaled image px), one cascade call each; they overlap
BANDS_PX = ((24, 36), (34, 60), (56, 4096))


@dataclass(frozen=True)
class FaceParams(Params):
    """Parameters of the face detector (paper values as defaults)."""

    cascade: str = param("haarcascade_frontalface_default.xml", "Haar cascade file in cv2.data")
    image_width_px: int = param(
        640, "width the image is scaled to before the cascade (paper: 320)", 32, 4096
    )
    scale_factor: float = param(1.2, "cascade scale step", 1.01, 3.0)
    min_neighbors: int = param(2, "cascade neighbours a face needs", 0, 50)
    equalize: bool = param(False, "equalise the grey histogram before the cascade")
    min_face_px: int = param(0, "smallest face side in the scaled image (0: the cascade's)", 0)
    depth_roi: bool = param(True, "scan each band of face sizes only where depth allows it")
    position: str = param(
        "body",
        "reported position: the body below the face, the face, or its plain flood-fill median",
        choices=("body", "face", "mask"),
    )
    body_depth_tol_m: float = param(0.5, "body mask: depth within this of the face's", 0.05, 3.0)
    floor_margin_m: float = param(0.05, "body mask: pixels this close to the floor dropped", 0, 1)
    min_body_px: int = param(400, "body mask: fewer pixels and the face point is reported", 0)
    max_depth_extent_m: float = param(0.30, "reject faces whose samples are deeper than this", 0)
    max_height_extent_m: float = param(0.40, "reject faces whose samples are taller than this", 0)
    min_depth_frac: float = param(0.3, "fraction of central samples that need depth", 0.0, 1.0)
    canny_low: float = param(30.0, "depth-Canny lower threshold (8-bit scaled depth)", 0, 1000)
    canny_high: float = param(90.0, "depth-Canny upper threshold", 0.0, 1000.0)


@cache
def load_cascade(name: str) -> cv2.CascadeClassifier:
    """The Haar cascade shipped in the OpenCV wheel (loaded once per name)."""
    folder = cv2.data.haarcascades  # type: ignore[attr-defined]
    path = Path(folder) / name
    cascade = cv2.CascadeClassifier(str(path))
    if cascade.empty():
        msg = f"{path}: not a loadable Haar cascade"
        raise DetectorError(msg)
    return cascade


class FaceDetector(BoxConfirmingDetector):
    """Haar faces on a downscaled grey image, kept when their depth samples look like a face."""

    name = "face"
    requires = frozenset({"rgb", "depth"})

    def __init__(self, params: FaceParams | None = None) -> None:
        self.params = params or FaceParams()
        self._cascade = load_cascade(self.params.cascade)

    def image_boxes(self, frame: Frame) -> list[tuple[Box, float]]:
        """The cascade's faces (x, y, w, h in the full image) and their weights."""
        assert frame.rgb is not None
        p = self.params
        h, w = frame.shape
        scale = p.image_width_px / w
        grey = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2GRAY)
        if p.image_width_px != w:
            size = (p.image_width_px, max(1, round(h * scale)))
            grey = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
        small = np.asarray(grey, np.uint8)
        if p.equalize:
            small = np.asarray(cv2.equalizeHist(small), np.uint8)
        return [
            ((int(bx / scale), int(by / scale), int(bw / scale), int(bh / scale)), weight)
            for (bx, by, bw, bh), weight in self._faces(frame, small, scale)
        ]

    def _faces(
        self, frame: Frame, small: npt.NDArray[np.uint8], scale: float
    ) -> list[tuple[tuple[int, int, int, int], float]]:
        """Face boxes (x, y, w, h) in the scaled image with their cascade weights.

        With ``depth_roi`` each band of window sizes only scans the part of the image whose
        depth (and height above the floor) allows a face of that size; overlapping
        detections of neighbouring bands are merged (the stronger kept).
        """
        p = self.params
        if not p.depth_roi:
            return self._cascade_on(small, (0, 0), p.min_face_px, 0)
        found = []
        full = [(lo / scale, hi / scale) for lo, hi in BANDS_PX]
        for band in face_bands(frame, full):
            x0, y0, x1, y1 = (int(v * scale) for v in band.roi)
            lo, hi = max(round(band.min_px * scale), p.min_face_px), round(band.max_px * scale)
            if lo <= hi:
                found += self._cascade_on(small[y0:y1, x0:x1], (x0, y0), int(lo), int(hi))
        return strongest(found)

    def _cascade_on(
        self, image: npt.NDArray[np.uint8], origin: tuple[int, int], min_px: int, max_px: int
    ) -> list[tuple[tuple[int, int, int, int], float]]:
        p = self.params
        if min(image.shape) < 24:
            return []
        boxes, _, weights = self._cascade.detectMultiScale3(
            image,
            p.scale_factor,
            p.min_neighbors,
            minSize=(min_px, min_px),
            maxSize=(max_px, max_px),
            outputRejectLevels=True,
        )
        return [
            ((int(x) + origin[0], int(y) + origin[1], int(w), int(h)), float(weight))
            for (x, y, w, h), weight in zip(boxes, np.ravel(weights), strict=True)
        ]

    def confirm(self, frame: Frame, box: Box, weight: float) -> PeoplePose | None:
        """The person of a face whose depth samples are face-sized, at its body or head."""
        p = self.params
        x0, y0, fw, fh = box
        grid_x, grid_y = np.meshgrid(
            np.arange(x0 + fw // 4, x0 + 3 * fw // 4, 2),
            np.arange(y0 + fh // 4, y0 + 3 * fh // 4, 2),
        )
        samples = geo.pixels_to_points(frame, grid_x.ravel(), grid_y.ravel())
        good = np.isfinite(samples[:, 2])
        if good.sum() < max(3, p.min_depth_frac * len(samples)):
            return None
        pts = samples[good]
        extent = pts.max(axis=0) - pts.min(axis=0)
        if extent[2] > p.max_depth_extent_m or extent[1] > p.max_height_extent_m:
            return None
        seed = (x0 + fw // 2, y0 + fh // 2)
        centre = geo.pixels_to_points(frame, [seed[0]], [seed[1]])[0]
        position = centre if np.isfinite(centre[2]) else np.median(pts, axis=0)
        attributes = {
            "face_box": f"{x0},{y0},{fw},{fh}",
            "face_depth_m": fmt(float(extent[2])),
            "face_height_m": fmt(float(extent[1])),
        }
        confidence = float(1.0 / (1.0 + np.exp(-weight)))
        if p.position == "body":
            canny = (p.canny_low, p.canny_high)
            body = body_mask(
                frame, seed, float(position[2]), p.body_depth_tol_m, p.floor_margin_m, canny
            )
            if body is not None and body.pixels >= p.min_body_px:
                attributes["face_position"] = ",".join(fmt(float(v)) for v in position)
                return pose_from_mask(
                    frame, body.crop, body.position, confidence, attributes, body.bbox
                )
        mask = geo.flood_fill(frame, seed, p.canny_low, p.canny_high)
        if mask is None:
            mask = np.zeros(frame.shape, np.bool_)
            mask[y0 : y0 + fh, x0 : x0 + fw] = True
        elif p.position == "mask":
            ys, xs = np.nonzero(mask)
            body_pts = geo.pixels_to_points(frame, xs[::4], ys[::4])
            position = np.nanmedian(body_pts, axis=0)
        return pose_from_mask(frame, mask, position, confidence, attributes)


def strongest(
    faces: list[tuple[tuple[int, int, int, int], float]],
) -> list[tuple[tuple[int, int, int, int], float]]:
    """The faces without those whose centre lies in a stronger face's box."""
    kept: list[tuple[tuple[int, int, int, int], float]] = []
    for box, weight in sorted(faces, key=lambda face: -face[1]):
        cx, cy = box[0] + box[2] / 2, box[1] + box[3] / 2
        if not any(k[0] <= cx <= k[0] + k[2] and k[1] <= cy <= k[1] + k[3] for k, _ in kept):
            kept.append((box, weight))
    return kept
