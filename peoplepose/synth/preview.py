"""Side-by-side preview images of rendered frames: RGB, depth in false colour, labels."""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

U8 = npt.NDArray[np.uint8]
MAX_PREVIEW_DEPTH_MM = 8000.0


def depth_colour(depth_mm: npt.NDArray[np.uint16]) -> U8:
    """Depth in millimetres as an RGB false-colour image, black where there is no reading."""
    scaled = np.clip(depth_mm.astype(np.float32) * (255.0 / MAX_PREVIEW_DEPTH_MM), 0, 255)
    colour = cv2.applyColorMap(scaled.astype(np.uint8), cv2.COLORMAP_TURBO)
    colour[depth_mm == 0] = 0
    return np.asarray(cv2.cvtColor(colour, cv2.COLOR_BGR2RGB), np.uint8)


def label_colour(labels: npt.NDArray[np.integer]) -> U8:
    """A user multimask as RGB: one hue per person id, black for nobody."""
    hue = ((labels.astype(np.int64) * 47) % 180).astype(np.uint8)
    hsv = np.stack([hue, np.full_like(hue, 220), np.where(labels > 0, 255, 0).astype(np.uint8)], -1)
    return np.asarray(cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB), np.uint8)


def preview(rgb: U8, depth_mm: npt.NDArray[np.uint16], labels: npt.NDArray[np.integer]) -> U8:
    """RGB | depth | labels side by side (H x 3W x 3, RGB order)."""
    return np.hstack([rgb, depth_colour(depth_mm), label_colour(labels)])
