"""The banded HOG pyramid: unrestricted it is OpenCV's detectMultiScale; bands follow the floor."""

from __future__ import annotations

import cv2
import numpy as np
from detector_scenes import real

from peoplepose.detectors import geometry as geo
from peoplepose.detectors import make_detector
from peoplepose.detectors.hog import scan as hs
from peoplepose.detectors.hog.detector import HogParams, people_hog

SIZE = (512, 384)  # the default resize 0.8 of 640x480


def test_unrestricted_scan_is_detect_multiscale() -> None:
    for name in ("alberto1", "david_arnaud2", "empty_lab"):
        frame = real("depth", name)
        assert frame.rgb is not None
        small = cv2.resize(frame.rgb, SIZE, interpolation=cv2.INTER_AREA)
        boxes, weights = people_hog().detectMultiScale(
            small, hitThreshold=0.0, winStride=(8, 8), scale=1.05
        )
        mine, mine_weights = hs.scan(people_hog(), small, 1.05, 8, 0.0, None)
        np.testing.assert_array_equal(mine, np.asarray(boxes).reshape(-1, 4))
        np.testing.assert_allclose(mine_weights, np.ravel(weights), rtol=1e-6)


def test_grouping_drops_lonely_windows_and_keeps_the_best_weight() -> None:
    rects = np.array([[10, 10, 64, 128], [12, 10, 64, 128], [10, 12, 64, 128], [300, 0, 64, 128]])
    boxes, weights = hs.group_rectangles(rects, np.array([0.5, 1.5, 0.2, 3.0]))
    np.testing.assert_array_equal(boxes, [[11, 11, 64, 128]])  # the lone window is dropped
    np.testing.assert_allclose(weights, [1.5])


def test_bands_hold_the_real_person_and_skip_levels_out_of_depth_range() -> None:
    frame = real("depth", "alberto1")
    plane = geo.ground_plane(frame)
    assert plane is not None
    scales = hs.level_scales(SIZE, 1.05)
    prior = HogParams().standing_prior()
    cam = frame.camera
    bands = hs.standing_bands(plane, cam.fy, cam.cy, 0.8, scales, (0.5, 8.0), prior)
    assert len(bands) == len(scales) and all(b is not None for b in bands)
    # the person stands 2.2 m away: HOG's window of them starts near the top of the image
    # on the level whose window is their height, and that level's band holds that row
    assert frame.rgb is not None
    small = cv2.resize(frame.rgb, SIZE, interpolation=cv2.INTER_AREA)
    boxes, _ = hs.scan(people_hog(), small, 1.05, 8, 0.0, bands)
    assert len(boxes) >= 1
    for _x, y, _w, h in boxes:
        level = int(np.argmin(np.abs(np.asarray(scales) - h / 128)))
        band = bands[level]
        assert band is not None and band.top_lo <= y <= band.top_hi + 8
        assert band.top_hi - band.top_lo < SIZE[1]  # the band is narrower than the image
    near = hs.standing_bands(plane, cam.fy, cam.cy, 0.8, scales, (0.5, 1.5), prior)
    assert near[0] is None and near[-1] is not None  # nobody far: the finest levels are skipped


def test_hog_with_standing_rows_finds_what_the_full_scan_finds_in_alberto1() -> None:
    full = make_detector("hog", standing_rows=False).detect(real("depth", "alberto1"))
    banded = make_detector("hog").detect(real("depth", "alberto1"))
    assert len(full) >= 1
    for position in full.positions():
        assert np.linalg.norm(banded.positions() - position, axis=1).min() < 0.05
