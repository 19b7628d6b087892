"""Fusion at the wall: a person ppm cuts from the wall on a head-and-shoulders profile is not
dropped by tabletop's silence; a cupboard's face cut by the image side, or a piece of the wall
cut out there by noisy depth edges, is not a body's slice."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.fusion.detector import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.ppm import PpmDetector
from peoplepose.detectors.profile import PROFILE_CHECKED
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames


def _frame(family: str, seed: int, index: int = 0) -> Frame:
    return list(render_frames(family, index + 1, seed, 10.0))[index].to_frame()


def _positions(frame: Frame, params: FusionParams) -> np.ndarray:
    frame.cache.clear()
    return FusionDetector(params).detect(frame).positions().reshape(-1, 3)


def _near(positions: np.ndarray, where: np.ndarray) -> bool:
    return bool(len(positions)) and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)


def test_tabletops_silence_does_not_drop_a_person_cut_from_the_wall() -> None:
    # wall tuning seeds 216 frame 1 (2.9 m away) and 255 frame 1 (5.5 m, 0.82 in view): a
    # person standing against the wall whom ppm cuts from it and accepts on a head and both
    # shoulders; tabletop's blob there is the wall's, so it reports nothing
    for seed, person in ((216, 0), (255, 0)):
        frame = _frame("wall", seed, 1)
        where = frame_truth(frame).positions[person]
        ppm = [
            p for p in PpmDetector().detect(frame).poses if np.linalg.norm(p.position - where) < 0.5
        ]
        assert [p.attributes.get("profile") for p in ppm] == [PROFILE_CHECKED]
        assert _near(_positions(frame, FusionParams()), where)
        assert not _near(_positions(frame, FusionParams(wall_cut_tabletop_blind=False)), where)


def _false_alarms(frame: Frame, params: FusionParams) -> np.ndarray:
    truth = frame_truth(frame).positions
    found = _positions(frame, params)
    return np.array([f for f in found if np.linalg.norm(truth - f, axis=1).min() > 0.5])


def test_a_cupboards_face_cut_by_the_image_side_is_not_a_body_slice() -> None:
    # wall tuning seed 32 frame 0: a cupboard against the wall cut by the left side, 2.7 m
    # away, 1.7 m tall; its face gives a side slice 0.8 m from the person beside it
    frame = _frame("wall", 32)
    alarms = _false_alarms(frame, FusionParams(side_flat_faces=False))
    assert len(alarms) == 1 and alarms[0][0] < -1.0  # at the left side
    assert len(_false_alarms(frame, FusionParams())) == 0


def test_body_slices_at_the_side_are_kept() -> None:
    # groups tuning seed 11 frame 0: the outer walker's arm and cut torso at the right side
    # (0.67 of its points on one plane); seed 20 frame 0: a leg alone at the left side (0.93
    # on one plane, a strip of columns along the line of sight: lower slices are not judged)
    for seed, side in ((11, 1.0), (20, -1.0)):
        frame = _frame("groups", seed)
        truth = frame_truth(frame).positions
        found = _positions(frame, FusionParams())
        paired = [k for k, t in enumerate(truth) if _near(found, t)]
        outer = int(np.argmax(side * truth[:, 0] / truth[:, 2]))  # nearest that side's edge
        assert outer in paired
        without = _positions(frame, FusionParams(side_flat_faces=False))
        assert paired == [k for k, t in enumerate(truth) if _near(without, t)]


def test_a_wall_fragment_cut_out_at_the_image_side_is_not_a_body_slice() -> None:
    # wall tuning seed 224 frame 0, no cupboard: noisy depth edges cut a piece of the back
    # wall and floor 3.7 m away out at each side of the view; each gave a side slice 1.2-1.9 m
    # from the two people standing at the wall, with the wall going on past its inner end
    frame = _frame("wall", 224)
    alarms = _false_alarms(frame, FusionParams(side_surface_edges=False))
    assert len(alarms) == 2 and sorted(np.sign(alarms[:, 0])) == [-1.0, 1.0]
    assert len(_false_alarms(frame, FusionParams())) == 0


def test_body_slices_end_at_their_silhouette() -> None:
    # groups tuning seeds 11 (an arm and cut torso at the right side), 20 (a leg alone at the
    # left) and 55 (slices at both sides): the background lies past each slice's inner end
    for seed in (11, 20, 55):
        frame = _frame("groups", seed)
        truth = frame_truth(frame).positions
        found = _positions(frame, FusionParams())
        without = _positions(frame, FusionParams(side_surface_edges=False))
        paired = [k for k, t in enumerate(truth) if _near(found, t)]
        assert paired == [k for k, t in enumerate(truth) if _near(without, t)]
        assert len(found) == len(without)
