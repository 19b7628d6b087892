"""The chunk splitter gives what the mcap library's own chunk reader gives, and names bad chunks."""

from __future__ import annotations

import io
import struct
from pathlib import Path
from typing import BinaryIO

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk

from peoplepose.errors import ChunkFormatError
from peoplepose.io.mcap.chunks import chunk_messages, chunk_prefix, read_chunk_bytes
from peoplepose.io.mcap.writer import McapWriter
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording


def stored_chunks(path: Path) -> list[bytes]:
    """Every chunk record of ``path``, as stored."""
    with path.open("rb") as handle:
        return stored_chunks_of(handle)


def stored_chunks_of(handle: BinaryIO) -> list[bytes]:
    """Every chunk record of the MCAP open in ``handle``, as stored."""
    summary = make_reader(handle).get_summary()
    assert summary is not None
    return [read_chunk_bytes(handle, index)[0] for index in summary.chunk_indexes]


def library_messages(record: bytes) -> list[tuple[int, int, int, bytes]]:
    chunk = Chunk.read(ReadDataStream(io.BytesIO(record[9:])))
    return [
        (m.channel_id, m.log_time, m.publish_time, bytes(m.data))
        for m in breakup_chunk(chunk)
        if isinstance(m, Message)
    ]


def ours(record: bytes) -> list[tuple[int, int, int, bytes]]:
    return [
        (m.channel_id, m.log_time, m.publish_time, bytes(m.data)) for m in chunk_messages(record)
    ]


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("chunks") / "lab.mcap"
    return write_recording(path, scene="lab", frames=12, seed=3, width=80, height=60)


def test_same_messages_as_the_mcap_library_on_a_synthetic_recording(synthetic: Path) -> None:
    records = stored_chunks(synthetic)
    assert records
    for record in records:
        expected = library_messages(record)
        assert expected
        assert ours(record) == expected


@pytest.mark.parametrize("name", ["mcap/rosbag2_talker.mcap", "mcap/amber_soccer_goal_12.mcap"])
def test_same_messages_as_the_mcap_library_on_real_files(shared_data: Path, name: str) -> None:
    records = stored_chunks(shared_data / "recordings" / name)
    assert records
    total = 0
    for record in records:
        expected = library_messages(record)
        assert ours(record) == expected
        total += len(expected)
    assert total > 0


def with_compressed_length(record: bytes, delta: int) -> bytes:
    """``record`` with its stored-data length field moved by ``delta``."""
    (name_length,) = struct.unpack_from("<I", record, 9 + 28)
    at = 9 + 32 + name_length
    (length,) = struct.unpack_from("<Q", record, at)
    return record[:at] + struct.pack("<Q", length + delta) + record[at + 8 :]


def test_truncated_and_corrupt_chunks_are_named(synthetic: Path) -> None:
    record = stored_chunks(synthetic)[0]
    with pytest.raises(ChunkFormatError, match="not a chunk record"):
        chunk_messages(b"\x05" + record[1:])
    with pytest.raises(ChunkFormatError, match="stored bytes"):
        chunk_messages(with_compressed_length(record, 1))
    with pytest.raises(ChunkFormatError, match="ends inside its header"):
        chunk_messages(record[:45])
    (size,) = struct.unpack_from("<Q", record, 9 + 16)
    wrong_size = record[:25] + struct.pack("<Q", size + 1) + record[33:]
    with pytest.raises(ChunkFormatError, match="its header says"):
        chunk_messages(wrong_size)


def written_chunk(compression: str) -> bytes:
    """The one chunk record of an MCAP written with ``compression``, 40 messages."""
    out = io.BytesIO()
    writer = McapWriter(out, compression=compression)
    writer.start("ros2", "test")
    schema = writer.add_schema("s", "ros2msg", b"")
    writer.add_channel("/a", "cdr", schema, {}, channel_id=1)
    for i in range(40):
        writer.add_message(1, 1_000 + i, bytes(range(256)) * (1 + i % 7), 1_000 + i, i)
    writer.finish()
    out.seek(0)
    (record,) = stored_chunks_of(out)
    return record


@pytest.mark.parametrize("compression", ["zstd", "lz4", ""])
def test_a_prefix_read_gives_the_first_messages_and_stops(compression: str) -> None:
    record = written_chunk(compression)
    every = ours(record)
    assert len(every) == 40
    whole = chunk_prefix(record, lambda found: False, step=1 << 10)
    assert [(m.channel_id, m.log_time, m.publish_time, bytes(m.data)) for m in whole] == every
    first = chunk_prefix(record, lambda found: len(found) >= 3, step=1 << 10)
    assert 3 <= len(first) < 40
    assert [(m.channel_id, m.log_time, m.publish_time, bytes(m.data)) for m in first] == every[
        : len(first)
    ]


def test_a_prefix_read_refuses_a_chunk_longer_than_it_says(synthetic: Path) -> None:
    record = stored_chunks(synthetic)[0]
    (size,) = struct.unpack_from("<Q", record, 9 + 16)
    shorter_claim = record[:25] + struct.pack("<Q", size - 1) + record[33:]
    with pytest.raises(ChunkFormatError, match="its header says"):
        chunk_prefix(shorter_claim, lambda found: False)


def test_a_peeking_open_sees_the_same_streams(synthetic: Path) -> None:
    with open_recording(synthetic) as whole, open_recording(synthetic, peek=True) as peeked:
        assert peeked.streams == whole.streams
        assert peeked.roles == whole.roles
        assert [f.index for f in peeked.frames()] == [f.index for f in whole.frames()]
