"""Corrupt bags are refused with one line naming the file: broken ROS 1 message records under
``info``, a ROS 2 ``metadata.yaml`` that is no YAML."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from bagmaker import write_bag
from rosbags.rosbag1 import Reader as Rosbag1Reader

from peoplepose.cli import main
from peoplepose.commands.info import describe
from peoplepose.errors import RecordingError
from peoplepose.io.recording import open_recording


def _last_record(path: Path) -> tuple[int, int]:
    """The file offset and header length of the bag's last message record (by log time), which
    opening a bag and finding its first images do not read."""
    with Rosbag1Reader(path) as reader:
        entry = max(entry for index in reader.indexes.values() for entry in index)
        chunk = reader.chunks[entry.chunk_pos]
        assert chunk.datasize > entry.offset  # an uncompressed chunk: offsets are the file's
        at = chunk.datapos + entry.offset
    (header_length,) = struct.unpack_from("<I", path.read_bytes(), at)
    return at, header_length


def corrupted(path: Path, field: bytes, value: bytes) -> Path:
    """``path`` with the value of ``field`` in its last message record's header replaced."""
    raw = bytearray(path.read_bytes())
    at, header_length = _last_record(path)
    found = raw.find(field, at + 4, at + 4 + header_length)
    assert found > 0, field
    start = found + len(field)
    raw[start : start + len(value)] = value
    out = path.with_name(f"{path.stem}-bad-{field.decode().strip('=')}.bag")
    out.write_bytes(bytes(raw))
    return out


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_bag(tmp_path_factory.mktemp("bags") / "lab.bag", "ros1")


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        (b"op=", b"\x09", "ReaderError: Expected to find message data"),
        (b"conn=", struct.pack("<I", 77), "KeyError: 77"),
        (b"time=", struct.pack("<II", 1, 2), "AssertionError"),
    ],
    ids=["opcode", "connection", "time"],
)
def test_info_refuses_a_ros1_bag_with_a_corrupt_message_record(
    bag: Path, field: bytes, value: bytes, error: str, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = corrupted(bag, field, value)
    with open_recording(broken) as recording:  # opening alone reads the index only
        assert "depth" in recording.roles
    with pytest.raises(RecordingError, match=error) as caught:
        describe(broken)
    assert str(broken) in str(caught.value)
    assert main(["info", str(broken)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and str(broken) in lines[0] and error in lines[0]
    assert main(["info", str(bag)]) == 0


def test_an_unparsable_ros2_metadata_yaml_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = write_bag(tmp_path / "talker", "ros2-sqlite3")
    assert main(["info", str(folder)]) == 0
    metadata = folder / "metadata.yaml"
    text = metadata.read_text()
    metadata.write_text(text.replace("version:", "version: [9", 1))
    with pytest.raises(RecordingError, match=r"not valid YAML: .* at line \d+, column \d+"):
        describe(folder)
    capsys.readouterr()
    assert main(["info", str(folder)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert str(metadata) in lines[0] and "not valid YAML" in lines[0]


def test_a_ros2_bag_that_rosbags_refuses_for_another_reason_keeps_its_reason(
    tmp_path: Path,
) -> None:
    folder = write_bag(tmp_path / "talker", "ros2-sqlite3")
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: 99\n")
    with pytest.raises(RecordingError, match="unsupported ROS 2 bag: ") as caught:
        describe(folder)
    assert "\n" not in str(caught.value) and str(folder) in str(caught.value)
