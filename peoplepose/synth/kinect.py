"""A Kinect v1-like depth sensor model applied to exact z-depth.

Noise and quantisation live in disparity (Khoshelham & Elberink 2012): a 1/8-pixel disparity
step gives a depth resolution of about 3 mm at 1 m and 8 cm at 5 m, and a disparity noise of
0.063 px a random error of about 4 cm at 5 m, both growing with z^2. Beyond the range, on
some surfaces, at grazing angles, along depth edges and in the projector's shadow (the
projector sits 7.5 cm to the +x side of the IR camera) there is no reading.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

F32 = npt.NDArray[np.float32]
Mask = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class KinectModel:
    """Sensor constants (the 640x480 focal length for disparity, metres elsewhere)."""

    baseline_m: float = 0.075
    focal_px: float = 525.0
    disparity_step_px: float = 1.0 / 8.0
    disparity_noise_px: float = 0.063
    min_range_m: float = 0.5
    max_range_m: float = 8.0
    grazing_cos: float = 0.1
    edge_rel: float = 0.05
    edge_drop: float = 0.6
    border_frac: float = 0.012


def projector_shadow(z: F32, fx: float, baseline_m: float, tolerance_px: float = 0.3) -> Mask:
    """Pixels the projector (at +x) cannot light: a surface closer to it covers them.

    Pixel u at depth z is seen by the projector at u - fx b / z; it is in shadow when a
    pixel to its right lands left of it in projector coordinates (vectorised per row).
    """
    width = z.shape[1]
    columns = np.arange(width, dtype=np.float32)[None, :]
    with np.errstate(divide="ignore"):
        up = columns - np.float32(fx * baseline_m) / z
    up = np.where(np.isfinite(z), up, columns).astype(np.float32)
    right_min = np.minimum.accumulate(up[:, ::-1], axis=1)[:, ::-1]
    shifted = np.concatenate([right_min[:, 1:], np.full((z.shape[0], 1), np.inf, np.float32)], 1)
    return np.asarray(up > shifted + tolerance_px)


def depth_edges(z: F32, rel: float) -> Mask:
    """Pixels on the far side of a depth jump larger than ``rel`` times the near depth."""
    finite = np.where(np.isfinite(z), z, 100.0).astype(np.float32)
    low = cv2.erode(finite, np.ones((3, 3), np.uint8))
    return np.asarray((finite - low) > rel * low)


def kinect_depth(
    z: F32,
    facing_cos: F32,
    surface_dropout: F32,
    fx: float,
    rng: np.random.Generator,
    model: KinectModel | None = None,
) -> npt.NDArray[np.uint16]:
    """Exact z-depth (metres, inf = no hit) to Kinect-like uint16 millimetres (0 = no reading).

    ``facing_cos`` is |cos| of the angle between view ray and surface normal,
    ``surface_dropout`` the per-pixel probability that the material returns nothing.
    """
    m = model or KinectModel()
    height, width = z.shape
    valid = np.isfinite(z) & (z >= m.min_range_m) & (z <= m.max_range_m)
    valid &= facing_cos > m.grazing_cos
    valid &= rng.random(z.shape, dtype=np.float32) >= surface_dropout
    valid &= ~projector_shadow(z, fx, m.baseline_m)
    edges = depth_edges(z, m.edge_rel)
    valid &= ~(edges & (rng.random(z.shape, dtype=np.float32) < m.edge_drop))
    valid[:, : round(m.border_frac * width)] = False
    fb = m.focal_px * m.baseline_m
    with np.errstate(divide="ignore"):
        disparity = fb / np.where(valid, z, 1.0)
    coarse = rng.standard_normal((height // 2 + 1, width // 2 + 1), dtype=np.float32)
    correlated = np.repeat(np.repeat(coarse, 2, 0), 2, 1)[:height, :width]
    fine = rng.standard_normal(z.shape, dtype=np.float32)
    disparity = disparity + m.disparity_noise_px * (0.7 * correlated + 0.7 * fine)
    steps = np.maximum(np.round(disparity / m.disparity_step_px), 1.0)
    depth_mm = np.round(1000.0 * fb / (steps * m.disparity_step_px))
    return np.where(valid, np.clip(depth_mm, 1, 65535), 0).astype(np.uint16)
