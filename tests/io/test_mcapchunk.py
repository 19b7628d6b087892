"""The chunk splitter gives what the mcap library's own chunk reader gives, and names bad chunks."""

from __future__ import annotations

import io
import struct
from pathlib import Path

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk

from peoplepose.io.mcapchunk import ChunkFormatError, chunk_messages
from peoplepose.io.mcapwriter import read_chunk_bytes
from peoplepose.synth import write_recording


def stored_chunks(path: Path) -> list[bytes]:
    """Every chunk record of ``path``, as stored."""
    with path.open("rb") as handle:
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
