"""fusion's bodies cut by the top of the view beyond tabletop's clamp (``top_cut_bodies``): a
walker far off under a camera pitched down over the desks, whose head is out of view."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.depth import share_depth_work, subsampled
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.detectors.fusion.seated import SEATED, seated_found
from peoplepose.frame import Frame
from peoplepose.synth import render_frames

GATE_M = 0.5  # the scoring's gate
CLAMP_M = 4.75  # tabletop's clamp (5 m) less fusion's clamp_margin_m


def _frame(seed: int, index: int = 0) -> Frame:
    """Frame ``index`` of an office recording (a tuning seed)."""
    return list(render_frames("office", index + 1, seed, 10.0))[index].to_frame()


def _person(frame: Frame, person_id: int) -> np.ndarray:
    """The true place of one person of the frame."""
    assert frame.ground_truth is not None
    (place,) = [
        np.asarray(p.position)
        for p in frame.ground_truth.poses
        if int(p.attributes["person_id"]) == person_id
    ]
    return place


def _top_cut(frame: Frame, from_m: float) -> list[np.ndarray]:
    """The places of what fusion's seated pass proposes on a frame with bodies cut by the top
    taken from ``from_m`` on (its own floor fit, depth step and edges)."""
    params = FusionParams()
    plane = geo.ground_plane(frame)
    assert plane is not None
    step = params.depth_step_px
    small = subsampled(frame, step)
    share_depth_work(frame, small, step, (30.0, 90.0))
    found = seated_found(frame, small, plane, params, (30.0, 90.0), from_m)
    return [np.asarray(p.position) for p in found.poses]


def test_a_far_walker_whose_head_the_image_top_cuts_is_found() -> None:
    # office seed 0, person 4: walking 5 m away, 57 % in view, the head above the image top;
    # tabletop's clamp stops short of it and ppm needs a head
    frame = _frame(0)
    walker = _person(frame, 4)

    def near(params: FusionParams) -> list[str]:
        found = FusionDetector(params).detect(frame)
        return [
            p.attributes["sources"]
            for p in found.poses
            if np.linalg.norm(np.asarray(p.position) - walker) <= GATE_M
        ]

    sources = near(FusionParams())
    assert len(sources) == 1 and SEATED in sources[0].split(",")
    assert near(FusionParams(top_cut_bodies=False)) == []


def _near(places: list[np.ndarray], place: np.ndarray, gate: float = 0.3) -> int:
    return sum(np.linalg.norm(p - place) <= gate for p in places)


def test_within_tabletops_clamp_a_top_cut_blob_is_left_to_tabletop() -> None:
    # office seed 16: a panel 2.6 m away, 0.4 m wide, cut by the image top at 1.6 m; tabletop
    # sees what stands there whole, so the seated pass takes no top-cut blob that near
    frame = _frame(16)
    panel = np.array([-0.52, -0.71, 2.6])
    assert _near(_top_cut(frame, 0.5), panel) == 1
    assert _near(_top_cut(frame, CLAMP_M), panel) == 0


def test_what_runs_away_deeper_than_a_body_under_the_image_top_is_no_body() -> None:
    # corridor seed 0, frame 1: 0.7 m wide under the image top 6.3 m away, its readings 2.4 m
    # deep (a body's are a trunk's depth and the sensor's spread: 0.5 m there)
    frame = list(render_frames("corridor", 2, 0, 10.0))[1].to_frame()
    strip = np.array([-1.22, -2.55, 6.3])
    assert _near(_top_cut(frame, CLAMP_M), strip) == 0
