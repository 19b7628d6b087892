"""tabletop's table cut: seated people at desks are found apart from the desks, as an option."""

from __future__ import annotations

import pytest
from family_scenes import person, render

from peoplepose.cli import main
from peoplepose.detectors import make_detector
from peoplepose.frame import Frame
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth.bodies import Activity
from peoplepose.synth.furniture import office_desk, table


def _office(height_m: float, pitch_deg: float) -> Frame:
    """Two people seated behind desks (one with a front panel and a monitor), one standing."""
    pieces = office_desk(-0.8, 2.0, -0.2) + table(0.9, 2.0, 1.4, 0.7, 0.74)
    people = [
        person(1, -0.8, 2.45, Activity.SIT),
        person(2, 0.9, 2.45, Activity.SIT),
        person(3, 1.8, 3.5),
    ]
    return render(people, height_m, pitch_deg, pieces)[0]


@pytest.mark.parametrize(("height_m", "pitch_deg"), [(1.2, -10.0), (2.3, -30.0)])
def test_the_table_cut_finds_seated_people_that_desks_swallow_in_the_paper_blobs(
    height_m: float, pitch_deg: float
) -> None:
    frame = _office(height_m, pitch_deg)
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 3
    scores = {}
    for cut in (False, True):
        found = make_detector("tabletop", table_cut=cut).detect(frame)
        scores[cut] = score_frame(truth.positions, found.positions().reshape(-1, 3), 0.5)
    assert (scores[True].tp, scores[True].fp) == (3, 0)
    assert scores[False].tp + 1 <= scores[True].tp  # the paper's blobs miss a seated person


def test_the_table_cut_is_off_by_default_and_named_in_the_detectors_listing(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert make_detector("tabletop").params.table_cut is False
    assert main(["detectors"]) == 0
    listing = capsys.readouterr().out
    assert "table_cut " in listing and "EN 527" in listing
