"""The body-box limits: declared once in BodyBoxParams, each detector's paper values kept."""

from __future__ import annotations

import pytest

from peoplepose.detectors.base import make_detector
from peoplepose.detectors.humans import BodyBoxParams
from peoplepose.errors import ParameterError

LIMITS = ("min_width_m", "max_width_m", "min_height_m", "max_height_m")
LIMITS += ("min_thickness_m", "max_thickness_m")

# each detector's (min, max) width, height and thickness, as its paper or its tuning set them
DEFAULTS = {
    "tabletop": (0.2, 1.5, 1.0, 2.2, 0.0, 1.0),
    "ppm": (0.3, 1.0, 1.2, 2.1, 0.0, 1.0),
    "hog": (0.2, 1.5, 0.5, 2.3, 0.0, 1.2),
    "fusion": (0.3, 1.5, 1.0, 2.2, 0.0, 1.4),
}


@pytest.mark.parametrize("name", sorted(DEFAULTS))
def test_each_detector_keeps_its_own_body_box_defaults(name: str) -> None:
    params = make_detector(name).params
    assert isinstance(params, BodyBoxParams)
    assert tuple(getattr(params, limit) for limit in LIMITS) == DEFAULTS[name]


@pytest.mark.parametrize("name", sorted(DEFAULTS))
def test_body_box_limits_are_flat_keys_checked_in_range_and_order(name: str) -> None:
    assert make_detector(name, max_height_m=1.9).params.max_height_m == 1.9
    with pytest.raises(ParameterError, match=r"max_width_m must be in \[0, 5\]"):
        make_detector(name, max_width_m=6.0)
    with pytest.raises(ParameterError, match=r"min_height_m \(2\.0\) must not exceed"):
        make_detector(name, min_height_m=2.0, max_height_m=1.9)


def test_human_sized_takes_the_limits_inclusively() -> None:
    box = BodyBoxParams()
    assert box.human_sized(0.2, 1.0, 0.0) and box.human_sized(1.5, 2.2, 1.0)
    assert not box.human_sized(0.19, 1.7, 0.3)
    assert not box.human_sized(0.5, 2.21, 0.3)
    assert not box.human_sized(0.5, 1.7, 1.01)
