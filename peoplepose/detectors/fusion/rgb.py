"""The costly RGB checks of fusion's cascade, run only on the image regions of depth proposals.

HOG runs once on a proposal's crop scaled to ``height_px`` (so the pyramid has few levels);
the face cascade runs on the head region only, with its face size bounded from the depth.
A hit confirms the proposal: it stands at the proposal's position.
"""

from __future__ import annotations

import cv2
import numpy as np

from peoplepose.detectors.face.detector import load_cascade
from peoplepose.detectors.hog.detector import people_hog
from peoplepose.frame import Frame

Box = tuple[int, int, int, int]

FACE_SIZE_M = 0.16
HOG_WINDOW_PX = (64, 128)
HOG_CONTEXT = 1.2


def _sigmoid(x: float) -> float:
    return float(1.0 / (1.0 + np.exp(-x)))


def window_shaped(box: Box, width: int) -> Box:
    """``box`` widened about its centre (within the image) to at least ``HOG_CONTEXT`` x the
    window's aspect: a narrow crop would leave no room for the coarser levels of the pyramid,
    where a person filling the box fits HOG's window."""
    x, y, w, h = box
    want = min(width, max(w, round(h * HOG_CONTEXT * HOG_WINDOW_PX[0] / HOG_WINDOW_PX[1])))
    x0 = min(max(0, x - (want - w) // 2), width - want)
    return x0, y, want, h


def hog_in_box(
    frame: Frame, box: Box, height_px: int, scale: float, min_score: float = 0.0
) -> float | None:
    """HOG's confidence (sigmoid of its best window score) that a person fills ``box``: its
    windows on a crop widened to the window's shape, those centred on the box's columns and
    scoring at least ``min_score``."""
    assert frame.rgb is not None
    x, y, w, h = window_shaped(box, frame.shape[1])
    factor = height_px / h
    size = (max(HOG_WINDOW_PX[0], round(w * factor)), max(HOG_WINDOW_PX[1], round(h * factor)))
    crop = cv2.resize(frame.rgb[y : y + h, x : x + w], size, interpolation=cv2.INTER_AREA)
    boxes, weights = people_hog().detectMultiScale(
        crop, hitThreshold=0.0, winStride=(8, 8), scale=scale
    )
    if len(boxes) == 0:
        return None
    found = np.asarray(boxes, np.float64).reshape(-1, 4)
    centre = x + (found[:, 0] + found[:, 2] / 2) * w / size[0]
    inside = (centre >= box[0]) & (centre <= box[0] + box[2])
    best = float(np.max(np.ravel(weights)[inside], initial=-np.inf))
    return _sigmoid(best) if best >= min_score else None


def face_in_box(frame: Frame, box: Box, z_m: float, face_px: int, slack: float) -> float | None:
    """The cascade's confidence that a face of the size expected at depth ``z_m`` is in ``box``."""
    assert frame.rgb is not None
    x, y, w, h = box
    expected = FACE_SIZE_M * frame.camera.fx / z_m
    factor = min(face_px / expected, 2.0)
    size = (max(24, round(w * factor)), max(24, round(h * factor)))
    grey = cv2.cvtColor(frame.rgb[y : y + h, x : x + w], cv2.COLOR_RGB2GRAY)
    small = cv2.resize(grey, size, interpolation=cv2.INTER_AREA)
    face = expected * factor
    lo, hi = max(20, round(face / slack)), max(21, round(face * slack))
    cascade = load_cascade("haarcascade_frontalface_default.xml")
    boxes, _, weights = cascade.detectMultiScale3(
        small, 1.1, 2, minSize=(lo, lo), maxSize=(hi, hi), outputRejectLevels=True
    )
    if len(boxes) == 0:
        return None
    return _sigmoid(float(np.max(weights)))
