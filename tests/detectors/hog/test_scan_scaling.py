"""The banded HOG pyramid scaled with the SIMD bilinear finds what the bit-exact one finds."""

from __future__ import annotations

import cv2
import numpy as np
from detector_scenes import real

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.hog import scan as hs
from peoplepose.detectors.hog.detector import HogParams, people_hog

SIZE = (320, 240)  # fusion's whole-frame pass: resize 0.5 of 640x480, pyramid step 1.1


def test_fast_levels_keep_the_boxes_of_the_exact_ones_on_real_people() -> None:
    for name in ("juggling1", "juggling2", "juggling3"):
        frame = real("depth", name)
        plane = geo.ground_plane(frame)
        assert frame.rgb is not None and plane is not None
        small = cv2.resize(frame.rgb, SIZE, interpolation=cv2.INTER_AREA)
        scales = hs.level_scales(SIZE, 1.1)
        cam = frame.camera
        bands = hs.standing_bands(
            plane, cam.fy, cam.cy, 0.5, scales, (0.5, 8.0), HogParams().standing_prior()
        )
        exact, exact_w = hs.scan(people_hog(), small, 1.1, 8, 0.0, bands)
        fast, fast_w = hs.scan(people_hog(), small, 1.1, 8, 0.0, bands, exact=False)
        assert len(exact) >= 1 and len(fast) == len(exact)
        order_e, order_f = np.lexsort(exact.T[::-1]), np.lexsort(fast.T[::-1])
        np.testing.assert_allclose(fast[order_f], exact[order_e], atol=4)  # pixels
        np.testing.assert_allclose(fast_w[order_f], exact_w[order_e], atol=0.1)
