"""fusion's cut_head_fronts: a person's outline seen only on blobs cut by the top and a side
of the depth in view does not spare a flat front (a wall strip, a cabinet's face) from
flat_front_weight."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.synth import render_frames

# home family, seed 3, frame 0: the back wall's corner strip at the right side, cut by the top
# and the side of the image (its top edge leaves a head-wide top over wider "shoulders"), and
# two people in full view
STRIP = np.array([2.52, -1.21, 4.6])


def _reported() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    frame = next(iter(render_frames("home", 1, 3, 10.0))).to_frame()
    assert frame.ground_truth is not None
    truth = np.array([p.position for p in frame.ground_truth.poses])
    out = []
    for on in (True, False):
        frame.cache.clear()
        found = FusionDetector(FusionParams(cut_head_fronts=on)).detect(frame)
        out.append(found.positions().reshape(-1, 3))
    return truth, out[0], out[1]


def _near(positions: np.ndarray, where: np.ndarray) -> bool:
    return len(positions) > 0 and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)


def test_a_wall_strip_cut_at_the_top_is_judged_by_its_flat_front() -> None:
    truth, on, off = _reported()
    assert _near(off, STRIP)  # its cut top reads as a head over shoulders
    assert not _near(on, STRIP)
    assert len(truth) == 2
    for person in truth:  # the people in view keep their outline
        assert _near(on, person), person
