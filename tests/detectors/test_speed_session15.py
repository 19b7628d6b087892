"""Session 15's shortcuts for speed give what the plain ways give, bit for bit."""

from __future__ import annotations

import cv2
import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion.shape import (
    HIPS_M,
    LAYER_M,
    MIN_LAYER_POINTS,
    MIN_STEM_LAYERS,
    STEM_FLOOR_M,
    STEM_QUANTILE,
    mask_row_ends,
    stem_width,
)
from peoplepose.detectors.poses import pose_from_mask
from peoplepose.frame import CameraModel, Frame


def _masks(seed: int, count: int) -> list[np.ndarray]:
    """Random blobby masks of random shapes, sparse to dense (boolean)."""
    rng = np.random.default_rng(seed)
    masks = [np.zeros((7, 9), np.bool_), np.ones((5, 4), np.bool_)]
    for _ in range(count):
        shape = tuple(int(v) for v in rng.integers(1, 250, 2))
        mask = rng.random(shape) < rng.uniform(0.01, 0.7)
        masks.append(cv2.dilate(mask.view(np.uint8), np.ones((3, 3), np.uint8)) > 0)
    return masks


def test_kept_components_equal_components_on_the_kept_labels() -> None:
    rng = np.random.default_rng(3)
    for mask in _masks(3, 150):
        min_px = int(rng.choice([1, 2, 9, 40, 300]))
        labels, kept, stats = geo.components(mask, min_px)
        for image in (mask, mask.view(np.uint8) * np.uint8(255)):
            fast_labels, fast_kept, fast_stats = geo.kept_components(image, min_px)
            assert np.array_equal(fast_labels, labels) and fast_kept == kept
            assert fast_stats.shape == stats.shape
            assert np.array_equal(fast_stats[kept], stats[kept])
            others = np.setdiff1d(np.arange(len(stats)), kept)
            assert not fast_stats[others].any()


def test_labelled_equals_components_labels_and_ids() -> None:
    for mask in _masks(4, 100):
        labels, kept, _ = geo.components(mask)
        fast_labels, fast_kept = geo.labelled(mask.view(np.uint8))
        assert np.array_equal(fast_labels, labels) and fast_kept == kept


def _plain_stem(lateral: np.ndarray, heights: np.ndarray, top: float, layers: int) -> float:
    """stem_width as it was written first: one np.ptp per layer, by boolean masks."""
    widths = []
    for start in np.arange(STEM_FLOOR_M, top - HIPS_M - 1e-9, LAYER_M):
        layer = lateral[(heights >= start) & (heights < start + LAYER_M)]
        if len(layer) >= MIN_LAYER_POINTS:
            widths.append(float(np.ptp(layer)))
    if len(widths) < max(MIN_STEM_LAYERS, layers):
        return float("nan")
    if layers > 0:
        return float(np.partition(widths, layers - 1)[layers - 1])
    return float(np.percentile(widths, STEM_QUANTILE))


def test_stem_widths_by_reduceat_equal_one_ptp_a_layer() -> None:
    rng = np.random.default_rng(6)
    measured = 0
    for _ in range(600):
        n = int(rng.integers(0, 500))
        lateral = rng.normal(size=n) * rng.uniform(0.01, 0.3)
        top = float(rng.uniform(0.5, 2.0))
        heights = rng.uniform(0.0, top, n)
        edges = np.arange(STEM_FLOOR_M, top - HIPS_M, LAYER_M)
        if len(edges):  # some points exactly on the layers' starts and ends
            pick = rng.random(n) < 0.2
            heights[pick] = rng.choice(np.r_[edges, edges + LAYER_M], int(pick.sum()))
        for layers in (0, 4, 6):
            want = _plain_stem(lateral, heights, top, layers)
            got = stem_width(lateral, heights, top, layers)
            assert got == want or (np.isnan(got) and np.isnan(want))
            measured += not np.isnan(want)
    assert measured > 300


def test_mask_row_ends_on_the_asked_rows_equal_the_whole_masks() -> None:
    rng = np.random.default_rng(7)
    camera = CameraModel(50.0, 50.0, 40.0, 30.0, 80, 60)
    frame = Frame(rgb=None, depth=np.ones((60, 80), np.float32), camera=camera)
    for _ in range(200):
        mask = np.zeros(frame.shape, np.bool_)
        y, x = (int(v) for v in rng.integers(0, 40, 2))
        mask[y : y + 20, x : x + 30] = rng.random((20, 30)) < 0.3
        if not mask.any():
            continue
        pose = pose_from_mask(frame, mask, (0.0, 0.0, 2.0), 1.0)
        held = pose.user.astype(np.bool_)
        first = np.argmax(held, axis=1) + pose.offset_x
        last = held.shape[1] - 1 - np.argmax(held[:, ::-1], axis=1) + pose.offset_x
        rows = np.flatnonzero(held.any(axis=1))
        asked = np.sort(rng.choice(rows, int(rng.integers(0, 3 * len(rows) + 1)))) + pose.offset_y
        left, right = mask_row_ends(pose, asked)
        assert left.dtype == right.dtype == np.intp
        assert np.array_equal(left, first[asked - pose.offset_y])
        assert np.array_equal(right, last[asked - pose.offset_y])
