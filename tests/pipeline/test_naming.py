"""Names from files and users never escape the output folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from peoplepose.pipeline.naming import people_topic, recording_stem, safe_name, unique_stems


@pytest.mark.parametrize("hostile", ["../../x", "..", "/etc/passwd", "a/../b", ".hidden", ""])
def test_safe_name_never_yields_a_path(hostile: str) -> None:
    name = safe_name(hostile)
    assert "/" not in name
    assert ".." not in name
    assert not name.startswith(".")
    assert name


def test_people_topic_is_one_level_below_people() -> None:
    assert people_topic("tabletop") == "/people/tabletop"
    assert people_topic("../../x") == "/people/x"


def test_recording_stem_of_file_and_folder(tmp_path: Path) -> None:
    folder = tmp_path / "bag_2024"
    folder.mkdir()
    assert recording_stem(tmp_path / "lab.mcap") == "lab"
    assert recording_stem(folder) == "bag_2024"


def test_unique_stems_disambiguates_clashing_names(tmp_path: Path) -> None:
    paths = [tmp_path / "a" / "rec.mcap", tmp_path / "b" / "rec.mcap", tmp_path / "rec.bag"]
    assert list(unique_stems(paths).values()) == ["rec", "rec-2", "rec-3"]
