"""fusion beyond tabletop_near_m: a human-sized tabletop blob there (weight 0.4, nobody else
in the depth sees it) is checked by HOG, which confirms the person it is."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion_params import FusionParams
from peoplepose.people import PeoplePoseList
from peoplepose.synth import render_frames

# living_room, seed 19: a person standing 3.7 m away, half hidden by the furniture; tabletop
# sees a human-sized blob (far: weight 0.8 x 0.5), ppm does not, HOG on the blob scores 2.6-3
STANDING = np.array([1.20, 0.08, 3.67])


def _seen(outs: list[PeoplePoseList]) -> int:
    def near(out: PeoplePoseList) -> bool:
        positions = out.positions().reshape(-1, 3)
        return len(positions) > 0 and bool(np.linalg.norm(positions - STANDING, axis=1).min() < 0.5)

    return sum(near(out) for out in outs)


def test_hog_confirms_a_far_person_only_a_far_tabletop_blob_proposes() -> None:
    frames = [f.to_frame() for f in render_frames("living_room", 5, 19, 30.0)]
    assert FusionParams().roi_min_support <= 0.4
    now = FusionDetector()
    assert _seen([now.detect(frame) for frame in frames]) >= 4
    for frame in frames:
        frame.cache.clear()
    before = FusionDetector(FusionParams(roi_min_support=0.45))  # far blobs were not checked
    assert _seen([before.detect(frame) for frame in frames]) == 0
