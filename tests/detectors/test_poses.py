"""A pose from a full-image mask: cropped to the mask's bounding box."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.poses import pose_from_mask
from peoplepose.frame import Frame


def test_a_pose_is_cropped_to_its_masks_bounding_box(scene: Frame) -> None:
    rng = np.random.default_rng(5)
    h, w = scene.shape
    for _ in range(20):
        mask = np.zeros((h, w), np.bool_)
        x0, y0 = int(rng.integers(0, w - 20)), int(rng.integers(0, h - 20))
        mask[y0 : y0 + 20, x0 : x0 + 20] = rng.random((20, 20)) < 0.3
        ys, xs = np.nonzero(mask)
        pose = pose_from_mask(scene, mask, (0.0, 0.0, 1.0), 0.5)
        box = (int(xs.min()), int(ys.min()), int(np.ptp(xs)) + 1, int(np.ptp(ys)) + 1)
        assert pose.bbox == box
        crop = mask[box[1] : box[1] + box[3], box[0] : box[0] + box[2]]
        assert pose.user is not None and np.array_equal(pose.user > 0, crop)
        assert pose.depth is not None and pose.depth.shape == crop.shape
    empty = pose_from_mask(scene, np.zeros((h, w), np.bool_), (0.0, 0.0, 1.0), 0.5)
    assert empty.bbox == (0, 0, 0, 0) and empty.mask_pixels == 0
