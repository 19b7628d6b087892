"""A chunked MCAP writer that can also copy chunks from another MCAP file as they are stored.

``mcap.writer.Writer`` compresses every message again. This writer builds its own chunks
the same way (lz4 or zstd, CRCs, message indexes) and, with ``copy_chunk``, appends a stored
chunk record and its message indexes byte for byte, so an input's messages are copied without
being decompressed and compressed again. Schemas and channels are written in the data section
(outside chunks) and may be given the ids they have in the file being copied.
"""

from __future__ import annotations

import dataclasses
import struct
import zlib
from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import IO

import lz4.frame
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

from peoplepose.io.filecopy import copy_range
from peoplepose.io.mcap.chunks import FileRecords, StoredChunk, chunk_run_end
from peoplepose.io.mcap.records import (
    CHUNK,
    CHUNK_DATA_LENGTH,
    CHUNK_HEAD,
    FOOTER,
    FOOTER_CRC_PART,
    MAGIC,
    MESSAGE,
    MESSAGE_HEAD,
    MESSAGE_INDEX,
    MESSAGE_INDEX_HEAD,
    RECORD_HEAD,
)
from peoplepose.io.stored import Payload

CHUNK_BYTES = 1 << 20
COMPRESSORS = {"lz4": lz4.frame.compress, "zstd": zstandard.compress, "": bytes}
_MESSAGE_BODY = MESSAGE_HEAD.size - RECORD_HEAD.size
_INDEX_BODY = MESSAGE_INDEX_HEAD.size - RECORD_HEAD.size
_CHUNK_BODY = CHUNK_HEAD.size - RECORD_HEAD.size + CHUNK_DATA_LENGTH.size


class _MessageChunk:
    """The message records of the chunk being built, packed with one ``struct`` call each
    (``mcap``'s ChunkBuilder writes every field through a Python data stream), and their
    message index entries per channel."""

    def __init__(self) -> None:
        self.data = bytearray()
        self.entries: dict[int, list[int]] = {}  # channel id -> log time, offset, log time, ...
        self.start_time = 0
        self.end_time = 0
        self.messages = 0

    def add(
        self, channel_id: int, sequence: int, log_time: int, publish_time: int, data: Payload
    ) -> None:
        """Append one message record."""
        if self.messages == 0 or log_time < self.start_time:
            self.start_time = log_time
        self.end_time = max(self.end_time, log_time)
        self.entries.setdefault(channel_id, []).extend((log_time, len(self.data)))
        self.data += MESSAGE_HEAD.pack(
            MESSAGE,
            _MESSAGE_BODY + len(data),
            channel_id,
            sequence,
            log_time,
            publish_time,
        )
        self.data += data
        self.messages += 1

    def index_records(self) -> list[tuple[int, bytes]]:
        """Each channel's message index record, in the order the channels first appeared."""
        found = []
        for channel_id, entries in self.entries.items():
            size = 8 * len(entries)
            head = MESSAGE_INDEX_HEAD.pack(MESSAGE_INDEX, _INDEX_BODY + size, channel_id, size)
            found.append((channel_id, head + struct.pack(f"<{len(entries)}Q", *entries)))
        return found


def _emit(builder: RecordBuilder, out: IO[bytes]) -> None:
    out.write(builder.end())  # type: ignore[no-untyped-call]


def _group(
    builder: RecordBuilder, start: int, opcode: Opcode, records: Sequence[McapRecord]
) -> SummaryOffset:
    begin = builder.count
    for record in records:
        record.write(builder)
    length = builder.count - begin
    return SummaryOffset(group_opcode=opcode, group_start=start + begin, group_length=length)


class McapWriter:
    """Writes one MCAP stream: ``start``, schemas, channels, messages and chunks, ``finish``."""

    def __init__(self, out: IO[bytes], compression: str = "lz4") -> None:
        if compression not in COMPRESSORS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSORS)}")
        self._out = out
        self._compress = COMPRESSORS[compression]
        self._compression = compression
        self._builder = RecordBuilder()
        self._chunk = _MessageChunk()
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self._chunks: list[ChunkIndex] = []
        self._counts: defaultdict[int, int] = defaultdict(int)
        self._messages = 0
        self._start_time: int | None = None
        self._end_time = 0
        self._attachments: list[AttachmentIndex] = []
        self._metadata: list[MetadataIndex] = []

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the header."""
        self._out.write(MAGIC)
        Header(profile=profile, library=library).write(self._builder)
        _emit(self._builder, self._out)

    def add_schema(
        self, name: str, encoding: str, data: bytes, schema_id: int | None = None
    ) -> int:
        """Write a schema record; its id is ``schema_id`` or the next free one."""
        schema_id = schema_id if schema_id is not None else max(self.schemas, default=0) + 1
        schema = Schema(id=schema_id, name=name, encoding=encoding, data=data)
        self.schemas[schema_id] = schema
        schema.write(self._builder)
        _emit(self._builder, self._out)
        return schema_id

    def add_channel(
        self,
        topic: str,
        message_encoding: str,
        schema_id: int,
        metadata: dict[str, str],
        channel_id: int | None = None,
    ) -> int:
        """Write a channel record; its id is ``channel_id`` or the next free one."""
        channel_id = channel_id if channel_id is not None else max(self.channels, default=0) + 1
        channel = Channel(
            id=channel_id,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata=metadata,
        )
        self.channels[channel_id] = channel
        channel.write(self._builder)
        _emit(self._builder, self._out)
        return channel_id

    def copy_file_records(self, source: IO[bytes], records: FileRecords) -> None:
        """Copy the metadata and attachment records ``records`` indexes in ``source`` as they
        are stored (in-kernel, in file order), indexed anew in the summary."""
        self.flush_chunk()
        indexes: list[MetadataIndex | AttachmentIndex] = [*records.metadata, *records.attachments]
        for index in sorted(indexes, key=lambda found: found.offset):
            moved = dataclasses.replace(index, offset=self._out.tell())
            copy_range(source, index.offset, index.length, self._out)
            if isinstance(moved, MetadataIndex):
                self._metadata.append(moved)
            else:
                self._attachments.append(moved)

    def _span(self, start: int, end: int) -> None:
        self._start_time = start if self._start_time is None else min(self._start_time, start)
        self._end_time = max(self._end_time, end)

    def add_message(
        self, channel_id: int, log_time: int, data: Payload, publish_time: int, sequence: int
    ) -> None:
        """Add one message to the chunk being built; a full chunk is written out."""
        self._chunk.add(channel_id, sequence, log_time, publish_time, data)
        self._counts[channel_id] += 1
        self._messages += 1
        self._span(log_time, log_time)
        if len(self._chunk.data) > CHUNK_BYTES:
            self.flush_chunk()

    def flush_chunk(self) -> None:
        """Write the chunk being built (if it holds a message) and its message indexes."""
        chunk = self._chunk
        if chunk.messages == 0:
            return
        stored = self._compress(chunk.data)
        name = self._compression.encode()
        head = CHUNK_HEAD.pack(
            CHUNK,
            _CHUNK_BODY + len(name) + len(stored),
            chunk.start_time,
            chunk.end_time,
            len(chunk.data),
            zlib.crc32(chunk.data),
            len(name),
        )
        chunk_bytes = b"".join((head, name, CHUNK_DATA_LENGTH.pack(len(stored)), stored))
        offsets = {}
        position = 0
        index_records = chunk.index_records()
        for channel_id, index_record in index_records:
            offsets[channel_id] = position
            position += len(index_record)
        indexes = b"".join(index_record for _, index_record in index_records)
        summary = ChunkIndex(
            message_start_time=chunk.start_time,
            message_end_time=chunk.end_time,
            chunk_start_offset=0,
            chunk_length=len(chunk_bytes),
            message_index_offsets=offsets,
            message_index_length=len(indexes),
            compression=self._compression,
            compressed_size=len(stored),
            uncompressed_size=len(chunk.data),
        )
        self._chunk = _MessageChunk()
        self._append(chunk_bytes, indexes, summary)

    def _append(self, record: bytes, indexes: bytes, index: ChunkIndex) -> None:
        """Write a chunk record and its message indexes; ``index`` offsets are relative."""
        start = self._out.tell()
        self._out.write(record)
        self._out.write(indexes)
        self._chunks.append(
            ChunkIndex(
                message_start_time=index.message_start_time,
                message_end_time=index.message_end_time,
                chunk_start_offset=start,
                chunk_length=len(record),
                message_index_offsets={
                    cid: start + len(record) + offset
                    for cid, offset in index.message_index_offsets.items()
                },
                message_index_length=len(indexes),
                compression=index.compression,
                compressed_size=index.compressed_size,
                uncompressed_size=index.uncompressed_size,
            )
        )

    def copy_chunk(self, stored: StoredChunk) -> None:
        """Write the chunk being built, then ``stored`` byte for byte."""
        self.flush_chunk()
        index = stored.index
        first = min(index.message_index_offsets.values(), default=0)
        relative = {cid: off - first for cid, off in index.message_index_offsets.items()}
        moved = dataclasses.replace(index, message_index_offsets=relative)
        self._append(stored.record, stored.message_indexes, moved)
        for channel_id, count in stored.counts.items():
            self._counts[channel_id] += count
            self._messages += count
        if stored.counts:
            self._span(index.message_start_time, index.message_end_time)

    def copy_chunk_run(
        self, source: IO[bytes], chunks: Sequence[ChunkIndex], counts: Mapping[int, int]
    ) -> None:
        """Write the chunks of ``source`` that lie back to back there, each record followed by
        its message indexes, with one in-kernel copy; ``counts`` are their messages per
        channel id."""
        self.flush_chunk()
        begin = chunks[0].chunk_start_offset
        end = chunk_run_end(chunks[-1])
        start = self._out.tell()
        copy_range(source, begin, end - begin, self._out)
        shift = start - begin
        for index in chunks:
            offsets = {cid: off + shift for cid, off in index.message_index_offsets.items()}
            moved = dataclasses.replace(
                index,
                chunk_start_offset=index.chunk_start_offset + shift,
                message_index_offsets=offsets,
            )
            self._chunks.append(moved)
        for channel_id, count in counts.items():
            self._counts[channel_id] += count
            self._messages += count
        if counts:
            self._span(
                min(c.message_start_time for c in chunks), max(c.message_end_time for c in chunks)
            )

    def finish(self) -> None:
        """Write the last chunk, the summary section, the footer and the closing magic."""
        self.flush_chunk()
        DataEnd(0).write(self._builder)
        _emit(self._builder, self._out)
        statistics = Statistics(
            message_count=self._messages,
            schema_count=len(self.schemas),
            channel_count=len(self.channels),
            attachment_count=len(self._attachments),
            metadata_count=len(self._metadata),
            chunk_count=len(self._chunks),
            message_start_time=self._start_time or 0,
            message_end_time=self._end_time,
            channel_message_counts=dict(self._counts),
        )
        start = self._out.tell()
        builder = self._builder
        groups = [
            _group(builder, start, Opcode.SCHEMA, list(self.schemas.values())),
            _group(builder, start, Opcode.CHANNEL, list(self.channels.values())),
            _group(builder, start, Opcode.STATISTICS, [statistics]),
            _group(builder, start, Opcode.CHUNK_INDEX, self._chunks),
        ]
        if self._attachments:
            groups.append(_group(builder, start, Opcode.ATTACHMENT_INDEX, self._attachments))
        if self._metadata:
            groups.append(_group(builder, start, Opcode.METADATA_INDEX, self._metadata))
        offsets_start = start + builder.count
        for group in groups:
            group.write(builder)
        summary: bytes = builder.end()  # type: ignore[no-untyped-call]
        crc = zlib.crc32(summary)
        footer_body = FOOTER.size - RECORD_HEAD.size
        crc = zlib.crc32(
            FOOTER_CRC_PART.pack(Opcode.FOOTER, footer_body, start, offsets_start), crc
        )
        self._out.write(summary)
        Footer(summary_start=start, summary_offset_start=offsets_start, summary_crc=crc).write(
            builder
        )
        _emit(builder, self._out)
        self._out.write(MAGIC)
