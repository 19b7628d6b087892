"""The MCAP writer's chunks: the same bytes as the mcap library's chunk builder makes, and
message indexes that point at their messages."""

from __future__ import annotations

import io
import zlib

import lz4.frame
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap._chunk_builder import ChunkBuilder
from mcap.reader import make_reader
from mcap.records import Chunk, Message, MessageIndex
from mcap.stream_reader import StreamReader

from peoplepose.io.mcap.writer import McapWriter

MESSAGES = st.lists(
    st.tuples(
        st.integers(1, 4),  # channel id
        st.integers(0, 2**32 - 1),  # sequence
        st.integers(0, 2**63 - 1),  # log time
        st.integers(0, 2**63 - 1),  # publish time
        st.binary(max_size=64),
    ),
    min_size=1,
    max_size=30,
)


def written(messages: list[tuple[int, int, int, int, bytes]], compression: str = "") -> bytes:
    """An MCAP with channels 1-4 and ``messages``, its chunks compressed by ``compression``."""
    out = io.BytesIO()
    writer = McapWriter(out, compression=compression)
    writer.start("ros2", "test")
    schema = writer.add_schema("s", "ros2msg", b"")
    for channel_id in range(1, 5):
        writer.add_channel(f"/t{channel_id}", "cdr", schema, {}, channel_id=channel_id)
    for channel_id, sequence, log_time, publish_time, data in messages:
        writer.add_message(channel_id, log_time, data, publish_time, sequence)
    writer.finish()
    return out.getvalue()


def reference_chunk(messages: list[tuple[int, int, int, int, bytes]]) -> ChunkBuilder:
    """The mcap library's chunk builder fed the same messages."""
    builder = ChunkBuilder()
    for channel_id, sequence, log_time, publish_time, data in messages:
        builder.add_message(
            Message(
                channel_id=channel_id,
                sequence=sequence,
                log_time=log_time,
                publish_time=publish_time,
                data=data,
            )
        )
    return builder


@settings(max_examples=60, deadline=None)
@given(MESSAGES)
def test_chunk_and_indexes_match_the_mcap_chunk_builder(
    messages: list[tuple[int, int, int, int, bytes]],
) -> None:
    records = list(StreamReader(io.BytesIO(written(messages)), emit_chunks=True).records)
    chunks = [r for r in records if isinstance(r, Chunk)]
    indexes = [r for r in records if isinstance(r, MessageIndex)]
    reference = reference_chunk(messages)
    assert len(chunks) == 1
    chunk = chunks[0]
    data = reference.end()
    assert chunk.data == data
    assert chunk.uncompressed_size == len(data)
    assert chunk.uncompressed_crc == zlib.crc32(data)
    assert chunk.message_start_time == reference.message_start_time
    assert chunk.message_end_time == reference.message_end_time
    assert indexes == list(reference.message_indices.values())


def test_every_index_entry_points_at_its_message() -> None:
    messages = [(1 + i % 3, i, 1_000 + 7 * (i % 5), i, bytes([i]) * i) for i in range(40)]
    records = StreamReader(io.BytesIO(written(messages)), emit_chunks=True).records
    found = list(records)
    chunk = next(r for r in found if isinstance(r, Chunk))
    for index in (r for r in found if isinstance(r, MessageIndex)):
        for log_time, offset in index.records:
            message = next(iter(StreamReader(io.BytesIO(chunk.data[offset:]), True).records))
            assert isinstance(message, Message)
            assert (message.channel_id, message.log_time) == (index.channel_id, log_time)


def test_lz4_chunks_read_back_with_the_mcap_reader() -> None:
    messages = [(1 + i % 4, i, 10 * i, 10 * i + 1, bytes(range(i % 200))) for i in range(300)]
    data = written(messages, compression="lz4")
    read = [
        (c.id, m.sequence, m.log_time, m.publish_time, m.data)
        for _, c, m in make_reader(io.BytesIO(data)).iter_messages(log_time_order=False)
    ]
    assert read == messages
    chunk = next(
        r for r in StreamReader(io.BytesIO(data), emit_chunks=True).records if isinstance(r, Chunk)
    )
    assert chunk.compression == "lz4"
    assert len(lz4.frame.decompress(chunk.data)) == chunk.uncompressed_size
