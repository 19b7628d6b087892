"""fusion on the home family's blobs cut by the image side: the small robot's pedestal judged
on a blob cut by the left or right side (``side_cut_pedestals``), a side slice of the furniture
by the camera out of domain (``side_near_cut``), a coat rack's pole measured at the side under
a coat as wide as shoulders (``side_cut_shoulders``)."""

from __future__ import annotations

import numpy as np
import pytest

from peoplepose.detectors.fusion import FusionDetector
from peoplepose.detectors.fusion.params import FusionParams
from peoplepose.frame import Frame
from peoplepose.metrics.truth import frame_truth
from peoplepose.synth import render_frames


def _reported(frame: Frame, params: FusionParams) -> np.ndarray:
    """fusion's positions (N, 3) on one frame, a new recording."""
    frame.cache.clear()
    return FusionDetector(params).detect(frame).positions().reshape(-1, 3)


def _near(positions: np.ndarray, where: np.ndarray) -> bool:
    return len(positions) > 0 and bool(np.linalg.norm(positions - where, axis=1).min() < 0.5)


def _dropped_only_by_option(frame: Frame, where: np.ndarray, off: FusionParams) -> None:
    """The object at ``where`` is reported with the option off (``off``), not with the
    defaults; every person, none of them at the object, is found the same either way, and at
    least one is found."""
    without = _reported(frame, off)
    on = _reported(frame, FusionParams())
    assert _near(without, where) and not _near(on, where)
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) > 0
    for person in truth.positions:
        assert _near(on, person) == _near(without, person)
        assert np.linalg.norm(person - where) > 0.5
    assert any(_near(on, person) for person in truth.positions)


@pytest.mark.parametrize(
    ("seed", "robot"),
    [(204, (0.81, 0.39, 1.68)), (215, (1.56, -0.26, 3.39))],
    ids=["seed 204, 1.7 m", "seed 215, 3.4 m"],
)
def test_a_robot_cut_by_the_image_side_is_a_pedestal(
    seed: int, robot: tuple[float, float, float]
) -> None:
    """Home seeds 204 and 215, first frame: the small robot stands at the right side of the
    view, its blob cut by it with its top in view, seen by tabletop alone; its top slice is
    wider than a head over a column narrower than its head box. Reported without
    side_cut_pedestals, not with it; the people in the room are found either way."""
    frame = next(iter(render_frames("home", 1, seed, 10.0))).to_frame()
    _dropped_only_by_option(frame, np.array(robot), FusionParams(side_cut_pedestals=False))


def test_a_side_slice_reaching_the_sensors_nearest_reading_is_out_of_domain() -> None:
    """Home seed 392, first frame: the sofa by the camera, cut by the left side of the view,
    gives a side slice 0.52 m away, its nearest points at the sensor's nearest reading.
    Reported without side_near_cut, not with it; the person 3.7 m away is found either way."""
    frame = next(iter(render_frames("home", 1, 392, 10.0))).to_frame()
    off = _reported(frame, FusionParams(side_near_cut=False))
    on = _reported(frame, FusionParams())
    near = off[off[:, 2] < FusionParams().near_range_m + 0.1]
    assert len(near) == 1 and not len(on[on[:, 2] < FusionParams().near_range_m + 0.1])
    truth = frame_truth(frame)
    assert truth is not None and len(truth.positions) == 1
    assert _near(on, truth.positions[0]) and _near(off, truth.positions[0])
    assert len(on) == len(off) - 1


def test_a_coat_rack_at_the_image_side_under_a_wide_coat_stands_on_its_pole() -> None:
    """Home seed 306, first frame: a coat rack 4.4 m away at the right side of the view, its
    blob (ppm's) cut by the side with its top in view, the coat showing shoulders at least
    min_width_m wide over the pole. side_cut_stems alone takes its pole for the side's cut and
    reports it; with side_cut_shoulders the pole is measured and the rack dropped; the people
    in the room are found either way."""
    frame = next(iter(render_frames("home", 1, 306, 10.0))).to_frame()
    rack = np.array((2.42, -0.81, 4.43))
    _dropped_only_by_option(frame, rack, FusionParams(side_cut_shoulders=False))
