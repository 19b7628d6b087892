"""Slice parts put together chunk by chunk give the messages of the recording done whole."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer
from mcaptools import messages

from peoplepose.errors import IncompatiblePartsError, RecordingError
from peoplepose.io.mcap.concat import concat_chunks
from peoplepose.io.recording import open_recording
from peoplepose.jobs.plan import plan_run
from peoplepose.pipeline.assemble import concat_mcaps, concat_messages
from peoplepose.pipeline.detect import detect_slice
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

SETTINGS = RunSettings(detectors=("multimask", "ppm"))


def summary_crc_holds(path: Path) -> bool:
    """The footer's CRC is that of the summary section and the footer's own fields."""
    data = path.read_bytes()
    footer = len(data) - 8 - 29
    assert data[footer] == 0x02
    summary_start, _, crc = struct.unpack_from("<QQI", data, footer + 9)
    return zlib.crc32(data[summary_start : footer + 25]) == crc


@pytest.fixture(scope="module")
def parts(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[Path], Path]:
    """The part MCAPs of a 30-frame recording cut into 10-frame slices, and the whole."""
    folder = tmp_path_factory.mktemp("assemble")
    path = write_recording(folder / "rec.mcap", scene="lab", frames=30, seed=3, width=80, height=60)
    units = plan_run([path], SETTINGS, slice_frames=10)[0].units
    assert len(units) == 3
    sliced = [
        detect_slice(path, "rec", SETTINGS, folder, unit.start_ns, unit.end_ns) for unit in units
    ]
    (folder / "whole").mkdir()
    whole = detect_slice(path, "rec", SETTINGS, folder / "whole")
    assert whole.mcap is not None and all(part.mcap is not None for part in sliced)
    return [part.mcap for part in sliced if part.mcap is not None], whole.mcap


def test_chunks_copied_equal_the_recording_done_whole(
    parts: tuple[list[Path], Path], tmp_path: Path
) -> None:
    files, whole = parts
    out = concat_chunks(files, tmp_path / "rec.mcap")
    found = messages(out)
    assert found == messages(whole)
    assert found == messages(concat_messages(files, tmp_path / "by_message.mcap"))
    with out.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == len(found)
    assert summary.statistics.chunk_count == len(summary.chunk_indexes)
    by_topic = {
        summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()
    }
    assert by_topic == {t: sum(1 for m in found if m[0] == t) for t in {m[0] for m in found}}
    assert summary_crc_holds(out) and summary_crc_holds(files[0])
    with open_recording(out) as recording:
        assert recording.roles["depth"].count == 30
        assert sum(1 for _ in recording.frames()) == 30


def _part(path: Path, topic: str, times: range) -> Path:
    with path.open("wb") as handle:
        writer = Writer(handle)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
        channel = writer.register_channel(topic, "cdr", schema)
        for time in times:
            writer.add_message(channel, time, b"\x00\x01\x00\x00" + bytes([time % 256]), time)
        writer.finish()  # type: ignore[no-untyped-call]
    return path


def test_parts_whose_ids_disagree_are_copied_message_by_message(tmp_path: Path) -> None:
    first = _part(tmp_path / "a.mcap", "/a", range(5))
    second = _part(tmp_path / "b.mcap", "/b", range(5, 9))
    with pytest.raises(IncompatiblePartsError, match=r"b\.mcap"):
        concat_chunks([first, second], tmp_path / "chunks.mcap")
    assert not list(tmp_path.glob("*.tmp")) and not (tmp_path / "chunks.mcap").exists()
    out = concat_mcaps([first, second], tmp_path / "out.mcap")
    assert [(m[0], m[1]) for m in messages(out)] == [("/a", t) for t in range(5)] + [
        ("/b", t) for t in range(5, 9)
    ]


def test_a_truncated_part_is_named_and_nothing_is_written(
    parts: tuple[list[Path], Path], tmp_path: Path
) -> None:
    files, _ = parts
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(files[1].read_bytes()[:-100])
    with pytest.raises(RecordingError, match=r"broken\.mcap"):
        concat_chunks([files[0], broken], tmp_path / "out.mcap")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.mcap"]
