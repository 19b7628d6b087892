"""Fusion runs its ppm with ppm's body cuts (``ppm_body_cuts``): a person by a corridor wall,
merged with it by the paper's ppm, is found."""

from __future__ import annotations

from peoplepose.detectors import make_detector
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import synth_frame


def test_a_person_by_a_corridor_wall_is_found_with_the_body_cuts_and_missed_without() -> None:
    # corridor seed 13 (neither a tuning nor a validation seed): over the near person's head
    # only the ceiling is seen, and ppm merges them with the side wall
    frame = synth_frame("corridor", 13, 0)
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 2
    found = {}
    for cuts in (True, False):
        people = make_detector("fusion", ppm_body_cuts=cuts).detect(frame).positions()
        score = score_frame(truth.positions, people, 0.5)
        found[cuts] = (score.tp, score.fp, score.fn)
    assert found == {True: (2, 0, 0), False: (1, 0, 1)}


def test_fusion_keeps_its_ppm_body_cuts_unless_asked_for_the_papers_ppm() -> None:
    on = make_detector("fusion").detectors["ppm"].params
    off = make_detector("fusion", ppm_body_cuts=False).detectors["ppm"].params
    assert (on.cut_walls, on.border_width, on.side_on_width_m > 0) == (True, True, True)
    assert (off.cut_walls, off.border_width, off.side_on_width_m) == (False, False, 0.0)
