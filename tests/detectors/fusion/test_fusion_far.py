"""fusion beyond tabletop_near_m: a human-sized tabletop blob there (weight 0.4, nobody else
in the depth sees it) is checked by HOG, which confirms the person it is; from a camera near
the floor, tabletop's blobs count in full farther away."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.domain import FrameDomain
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.people import PeoplePoseList
from peoplepose.synth import render_frames, synth_frame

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
    now = FusionDetector()
    assert _seen([now.detect(frame) for frame in frames]) >= 4
    for frame in frames:
        frame.cache.clear()
    # the blob is not checked; seated_heads also finds this person's head and shoulders over
    # the furniture (a proposal of its own), so it is off to leave the blob alone
    before = FusionDetector(FusionParams(roi_min_support=0.9, seated_heads=False))
    assert _seen([before.detect(frame) for frame in frames]) == 0


# low_robot, seed 33: a walker 3.8 m away at the right edge of the image, seen only by tabletop
# (a human-sized blob 3.66 m away); the camera 0.3-0.4 m above the floor looks up at them
EDGE_WALKER_X0 = 2.07


def test_a_camera_near_the_floor_trusts_tabletop_blobs_farther() -> None:
    frames = [f.to_frame() for f in render_frames("low_robot", 5, 33, 30.0)]
    level_frame = synth_frame("lab", 0, 0)
    low = FrameDomain.of(frames[0], 10.0, geo.ground_plane(frames[0]))
    level = FrameDomain.of(level_frame, 10.0, geo.ground_plane(level_frame))
    # ppm's border_width finds this walker cut by the image side whatever tabletop's range:
    # without the body cuts the walker is tabletop's alone, which the near range decides
    p = FusionParams(ppm_body_cuts=False)
    assert low.camera_m < p.low_camera_m < level.camera_m
    assert low.tabletop_near_m(p) == p.low_camera_near_m > level.tabletop_near_m(p)

    def seen(params: FusionParams) -> int:
        fusion = FusionDetector(params)
        count = 0
        for k, frame in enumerate(frames):
            frame.cache.clear()
            walker = np.array([EDGE_WALKER_X0 + 0.035 * k, 0.45, 3.79])
            positions = fusion.detect(frame).positions().reshape(-1, 3)
            count += len(positions) > 0 and np.linalg.norm(positions - walker, axis=1).min() < 0.5
        return count

    assert seen(p) == len(frames)
    assert seen(FusionParams(ppm_body_cuts=False, low_camera_near_m=p.tabletop_near_m)) == 0
    assert seen(FusionParams()) == len(frames)  # the defaults: ppm finds them too
