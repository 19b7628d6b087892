"""Registry, construction, parameter validation and the ``detectors`` command."""

from __future__ import annotations

import math

import numpy as np
import pytest

from peoplepose.cli import main
from peoplepose.detectors import REGISTRY, available_detectors, describe_detectors, make_detector
from peoplepose.detectors.ppm import PpmParams
from peoplepose.detectors.tabletop import TabletopParams
from peoplepose.errors import ParameterError
from peoplepose.frame import Frame

NAMES = ["face", "hog", "multimask", "ppm", "tabletop"]


def test_registry_holds_the_five_detectors_with_their_streams() -> None:
    assert set(NAMES) <= set(available_detectors())
    assert available_detectors() == sorted(available_detectors())
    assert REGISTRY["face"].requires == {"rgb", "depth"}
    assert REGISTRY["multimask"].requires == {"depth", "labels"}
    assert REGISTRY["tabletop"].requires == {"depth"}
    for name in NAMES:
        detector = make_detector(name)
        assert detector.name == name
        assert isinstance(detector.params, REGISTRY[name].params)


def test_make_detector_overrides_defaults_and_coerces_ints() -> None:
    detector = make_detector("tabletop", max_depth_m=4)
    assert detector.params.max_depth_m == 4.0
    assert isinstance(detector.params.max_depth_m, float)
    assert TabletopParams().min_blob_px == 3000


def test_unknown_detector_lists_the_valid_ones() -> None:
    with pytest.raises(
        ParameterError,
        match=r"unknown detector 'nope'; valid: face, .*hog, multimask, ppm, tabletop",
    ):
        make_detector("nope")


def test_unknown_parameter_lists_the_valid_ones() -> None:
    with pytest.raises(ParameterError, match=r"no parameter 'max_depth'; valid: .*max_depth_m"):
        make_detector("tabletop", max_depth=4.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"max_depth_m": math.nan}, r"max_depth_m must be a number in \[0, 20\], but got NaN"),
        ({"min_depth_m": -1.0}, r"min_depth_m must be in \[0, 20\], but got -1.0"),
        (
            {"min_depth_m": 3.0, "max_depth_m": 2.0},
            r"min_depth_m \(3.0\) must not exceed max_depth_m",
        ),
        ({"min_blob_px": "big"}, r"min_blob_px must be int, but got 'big'"),
        ({"human_size": 1}, r"human_size must be bool"),
    ],
)
def test_bad_parameter_values_name_the_parameter_and_range(
    kwargs: dict[str, object], match: str
) -> None:
    with pytest.raises(ParameterError, match=match):
        TabletopParams(**kwargs)  # type: ignore[arg-type]


def test_choice_parameters_reject_other_values() -> None:
    with pytest.raises(ParameterError, match=r"projection must be one of 'ground', 'xz'"):
        PpmParams(projection="yz")


def test_params_are_frozen() -> None:
    params = TabletopParams()
    with pytest.raises(AttributeError):
        params.max_depth_m = 3.0  # type: ignore[misc]


def test_describe_lists_every_parameter_with_unit_and_default() -> None:
    text = describe_detectors()
    for name in NAMES:
        assert f"{name}  (needs " in text
    line = next(line for line in text.splitlines() if line.split()[:1] == ["max_depth_m"])
    assert line.split()[:3] == ["max_depth_m", "m", "5.0"]
    blob = next(line for line in text.splitlines() if line.split()[:1] == ["min_blob_px"])
    assert blob.split()[1:4] == ["px", "3000", ">="]


def test_cli_detectors_prints_the_description(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["detectors"]) == 0
    out = capsys.readouterr().out
    assert out == describe_detectors() + "\n"
    assert "scale_factor" in out and "deg" in out


@pytest.mark.parametrize("name", NAMES)
def test_missing_stream_marks_the_frame_unavailable(name: str, scene: Frame) -> None:
    needed = sorted(REGISTRY[name].requires)[0]
    setattr(scene, needed, None)
    scene.stamp_ns = 42
    result = make_detector(name).detect(scene)
    assert not result.available
    assert result.poses == []
    assert (result.method, result.stamp_ns, result.frame_id) == (name, 42, "box")


def test_detectors_leave_the_frame_arrays_untouched(scene: Frame) -> None:
    depth = scene.depth.copy() if scene.depth is not None else None
    for name in NAMES:
        make_detector(name).detect(scene)
    assert depth is not None and scene.depth is not None
    np.testing.assert_array_equal(scene.depth, depth)
