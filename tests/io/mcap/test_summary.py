"""The summary reader gives what the mcap library's get_summary gives, and refuses bad ones."""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import make_reader
from mcap.summary import Summary

from peoplepose.errors import RecordingError
from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.mcap.summary import parse_summary, read_summary
from peoplepose.synth import write_recording

FOOTER_AND_MAGIC = 37


def fields(summary: Summary | None) -> dict[str, Any] | None:
    """Everything a Summary holds (it has no equality of its own)."""
    return None if summary is None else dict(vars(summary))


def library_summary(path: Path) -> Summary | None:
    with path.open("rb") as handle:
        return make_reader(handle).get_summary()


def ours(path: Path) -> Summary | None:
    with path.open("rb") as handle:
        return read_summary(handle, path.stat().st_size)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("summary") / "lab.mcap"
    return write_recording(path, scene="lab", frames=40, seed=3, width=160, height=120)


def test_same_summary_as_the_mcap_library_on_a_synthetic_recording(synthetic: Path) -> None:
    expected = fields(library_summary(synthetic))
    assert expected is not None and len(expected["chunk_indexes"]) > 1
    assert fields(ours(synthetic)) == expected


@pytest.mark.parametrize("name", ["mcap/rosbag2_talker.mcap", "mcap/amber_soccer_goal_12.mcap"])
def test_same_summary_as_the_mcap_library_on_real_files(shared_data: Path, name: str) -> None:
    path = shared_data / "recordings" / name
    expected = fields(library_summary(path))
    assert expected is not None and expected["chunk_indexes"]
    assert fields(ours(path)) == expected


def summary_section(path: Path) -> tuple[bytes, int]:
    """The bytes of ``path``'s summary section and where it starts."""
    data = path.read_bytes()
    (start,) = struct.unpack_from("<Q", data, len(data) - FOOTER_AND_MAGIC + 9)
    return data[start : len(data) - FOOTER_AND_MAGIC], start


def test_records_running_past_the_section_are_refused(synthetic: Path) -> None:
    section, _ = summary_section(synthetic)
    with pytest.raises((ValueError, struct.error)):
        parse_summary(section[:-5])
    (length,) = struct.unpack_from("<Q", section, 1)
    longer = section[:1] + struct.pack("<Q", length + 10_000) + section[9:]
    with pytest.raises(ValueError, match="runs past the section"):
        parse_summary(longer)


def test_a_footer_pointing_outside_the_file_is_named(synthetic: Path, tmp_path: Path) -> None:
    data = bytearray(synthetic.read_bytes())
    struct.pack_into("<Q", data, len(data) - FOOTER_AND_MAGIC + 9, len(data) + 100)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="outside the file"):
        ours(bad)
    with pytest.raises(RecordingError, match=str(bad)):
        McapSource(bad)
