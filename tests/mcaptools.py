"""MCAP files for tests: their messages, and copies rewritten with other chunking or payloads."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Channel, Schema
from mcap.records import Message as McapMessage
from mcap.writer import CompressionType, IndexType, Writer

Message = tuple[str, int, int, bytes]


def messages(path: Path) -> list[Message]:
    """(topic, log time, publish time, data) of every message, in log-time order, CRCs checked."""
    with path.open("rb") as handle:
        return [
            (channel.topic, message.log_time, message.publish_time, message.data)
            for _, channel, message in make_reader(handle, validate_crcs=True).iter_messages()
        ]


def rewritten(
    src: Path,
    out: Path,
    *,
    chunk_size: int = 50_000,
    compression: CompressionType = CompressionType.ZSTD,
    index_types: IndexType = IndexType.ALL,
    payload: Callable[[str, bytes], bytes] | None = None,
    before: Callable[[Writer], None] | None = None,
) -> Path:
    """``src``'s messages in log-time order written again with one schema record per topic,
    each payload passed through ``payload(topic, data)`` when given; ``before(writer)`` may
    add records ahead of the messages."""
    with src.open("rb") as handle, out.open("wb") as sink:
        writer = Writer(
            sink, chunk_size=chunk_size, compression=compression, index_types=index_types
        )
        writer.start(profile="ros2", library="test")
        if before is not None:
            before(writer)
        ids: dict[str, int] = {}
        for schema, channel, message in make_reader(handle).iter_messages():
            assert schema is not None
            if channel.topic not in ids:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.topic] = writer.register_channel(channel.topic, "cdr", sid)
            data = message.data if payload is None else payload(channel.topic, message.data)
            writer.add_message(ids[channel.topic], message.log_time, data, message.publish_time)
        writer.finish()
    return out


def copy_messages(
    writer: Writer, stored: Iterable[tuple[Schema | None, Channel, McapMessage]]
) -> None:
    """Write ``stored`` (as mcap's ``iter_messages`` gives it) into ``writer``, registering each
    schema and channel once, in the order they first appear."""
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    for schema, channel, message in stored:
        assert schema is not None
        if schema.id not in schemas:
            schemas[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
        if channel.id not in channels:
            channels[channel.id] = writer.register_channel(
                channel.topic, channel.message_encoding, schemas[schema.id]
            )
        writer.add_message(
            channels[channel.id], message.log_time, message.data, message.publish_time
        )
