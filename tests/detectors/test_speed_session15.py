"""Session 15's shortcuts for speed give what the plain ways give, bit for bit."""

from __future__ import annotations

import cv2
import numpy as np

from peoplepose.detectors import geometry as geo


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


def test_ppms_points_of_every_pixel_at_once_equal_each_groups_own() -> None:
    rng = np.random.default_rng(5)
    coeff = [rng.normal(size=(12, 16)).astype(np.float32) for _ in range(3)]
    z = rng.uniform(0.5, 9.0, (12, 16)).astype(np.float32)
    z[rng.random(z.shape) < 0.1] = np.nan
    flat_local = np.stack([c.reshape(-1) for c in coeff], 1) * z.reshape(-1, 1).astype(np.float64)
    for _ in range(50):
        members = np.sort(rng.choice(z.size, int(rng.integers(3, 60)), replace=False))
        zm = z.reshape(-1)[members].astype(np.float64)
        own = np.stack([c.reshape(-1)[members] * zm for c in coeff], 1)  # ppm's way before
        assert np.array_equal(flat_local[members], own, equal_nan=True)
