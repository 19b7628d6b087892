"""An MCAP whose summary cannot be used is read by a scan of its data section: the same
messages as the file with a good summary, and its metadata and attachments too."""

from __future__ import annotations

import logging
import struct
from pathlib import Path

import pytest
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.writer import Writer
from mcaptools import copy_messages

from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording

FOOTER = struct.Struct("<BQQQI")


def _written(src: Path, out: Path) -> Path:
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(sink, use_summary_offsets=False)
        writer.start(profile="ros2", library="test")
        writer.add_metadata("robot", {"name": "maggie"})
        copy_messages(writer, make_reader(handle).iter_messages())
        writer.finish()
    return out


def _with_short_index_record(path: Path, out: Path) -> Path:
    """``path`` with a 7-byte metadata index record first in its summary (as rosbags' own
    tests write them), the footer's summary CRC set to 0 (not computed)."""
    data = path.read_bytes()
    footer_at = len(data) - 8 - FOOTER.size
    opcode, length, summary_start, offsets, _ = FOOTER.unpack_from(data, footer_at)
    assert opcode == Opcode.FOOTER and summary_start and not offsets
    short = struct.pack("<BQ", Opcode.METADATA_INDEX, 7) + bytes(7)
    footer = FOOTER.pack(opcode, length, summary_start, 0, 0)
    body = data[:summary_start] + short + data[summary_start:footer_at]
    out.write_bytes(body + footer + data[footer_at + FOOTER.size :])
    return out


def test_a_summary_with_a_short_index_record_is_read_by_a_scan(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    src = write_recording(tmp_path / "rec.mcap", frames=4, width=80, height=60)
    good = _written(src, tmp_path / "good.mcap")
    bad = _with_short_index_record(good, tmp_path / "bad.mcap")
    with caplog.at_level(logging.WARNING):
        source = McapSource(bad)
    try:
        assert not source.indexed
        assert [i.name for i in source.file_records().metadata] == ["robot"]
    finally:
        source.close()
    assert "bad.mcap: malformed summary record" in caplog.text
    with open_recording(good) as rec:
        expected = [(m.topic, m.log_time_ns, m.sequence, bytes(m.data)) for m in rec.messages()]
    with open_recording(bad) as rec:
        found = [(m.topic, m.log_time_ns, m.sequence, bytes(m.data)) for m in rec.messages()]
        frames = list(rec.frames())
    assert found == expected and len(frames) == 4
