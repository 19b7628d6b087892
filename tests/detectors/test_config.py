"""TOML parameter files."""

from __future__ import annotations

from pathlib import Path

import pytest

from peoplepose.detectors import load_config, make_detector
from peoplepose.errors import ParameterError


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "params.toml"
    path.write_text(text)
    return path


def test_load_config_returns_checked_parameters(tmp_path: Path) -> None:
    path = write(
        tmp_path, "[detectors.tabletop]\nmax_depth_m = 4.0\n[detectors.hog]\nresize = 0.5\n"
    )
    config = load_config(path)
    assert config == {"tabletop": {"max_depth_m": 4.0}, "hog": {"resize": 0.5}}
    assert make_detector("tabletop", **config["tabletop"]).params.max_depth_m == 4.0


def test_other_tables_are_left_alone(tmp_path: Path) -> None:
    assert load_config(write(tmp_path, "[run]\njobs = 2\n")) == {}


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("[detectors.nope]\nx = 1\n", r"params.toml: unknown detector 'nope'"),
        (
            "[detectors.tabletop]\nmax_depth = 4.0\n",
            r"\[detectors.tabletop\] max_depth: .*no param",
        ),
        ("[detectors.tabletop]\nmin_blob_px = 'a'\n", r"\[detectors.tabletop\] min_blob_px: .*int"),
        ("[detectors.ppm]\nfov_deg = 500.0\n", r"\[detectors.ppm\] fov_deg: .*\[1, 180\]"),
        (
            "[detectors.tabletop]\nmin_depth_m = 3.0\nmax_depth_m = 2.0\n",
            r"\[detectors.tabletop\]: min_depth_m .* must not exceed max_depth_m",
        ),
        ("[detectors\n", r"params.toml: not valid TOML"),
    ],
)
def test_bad_config_names_file_detector_and_key(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        load_config(write(tmp_path, text))
