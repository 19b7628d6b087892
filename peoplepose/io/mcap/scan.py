"""The summary of an MCAP file rebuilt from its data section, for files whose summary is missing
or incomplete (the format allows both: channels, schemas, chunk and message indexes are all
optional in the summary).

One walk over the top-level records finds every schema and channel (top level or inside a
chunk), every chunk with the message index records that follow it, the metadata and
attachment records, and each message's channel and log time. Each chunk is decompressed once.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    Metadata,
    MetadataIndex,
    Schema,
)
from mcap.summary import Summary

from peoplepose.io.mcap.chunks import Seekable, chunk_payload
from peoplepose.io.mcap.guard import TopLevelRecords
from peoplepose.io.mcap.records import (
    CHUNK_FIELDS,
    MAGIC,
    MESSAGE_FIELDS,
    MESSAGE_INDEX_HEAD,
    RECORD_HEAD,
)


@dataclass
class ScannedSummary:
    """A summary rebuilt from the data section, the log times of each channel's messages, and
    whether any message lies outside a chunk (then only a scan reads them in order)."""

    summary: Summary
    times: dict[int, list[int]] = field(default_factory=dict)
    loose: bool = False


def _record(opcode: int, body: bytes) -> Schema | Channel:
    stream = ReadDataStream(io.BytesIO(body))
    record: Schema | Channel = (
        Schema.read(stream) if opcode == Opcode.SCHEMA else Channel.read(stream)
    )
    return record


def record_index(handle: Seekable, offset: int, length: int) -> MetadataIndex | AttachmentIndex:
    """The summary index of the metadata or attachment record of ``length`` bytes (opcode and
    length prefix included) at ``offset``."""
    handle.seek(offset)
    opcode, _ = RECORD_HEAD.unpack(handle.read(RECORD_HEAD.size))
    stream = ReadDataStream(io.BytesIO(handle.read(length - RECORD_HEAD.size)))
    if opcode == Opcode.METADATA:
        metadata = Metadata.read(stream)
        return MetadataIndex(offset=offset, length=length, name=metadata.name)
    if opcode != Opcode.ATTACHMENT:
        raise ValueError(f"record at {offset} is of opcode {opcode:#04x}, not metadata")
    attachment = Attachment.read(stream)
    return AttachmentIndex(
        offset=offset,
        length=length,
        log_time=attachment.log_time,
        create_time=attachment.create_time,
        data_size=len(attachment.data),
        name=attachment.name,
        media_type=attachment.media_type,
    )


class _Walk:
    """The state of one walk over the data section."""

    def __init__(self) -> None:
        self.found = ScannedSummary(Summary())

    def definition(self, opcode: int, body: bytes) -> None:
        record = _record(opcode, body)
        if isinstance(record, Schema):
            self.found.summary.schemas.setdefault(record.id, record)
        else:
            self.found.summary.channels.setdefault(record.id, record)

    def message(self, body: memoryview | bytes) -> int:
        channel_id, _, log_time, _ = MESSAGE_FIELDS.unpack_from(body, 0)
        self.found.times.setdefault(channel_id, []).append(log_time)
        return int(log_time)

    def chunk(self, offset: int, record: bytes) -> ChunkIndex:
        """The index of the chunk record at ``offset`` (message indexes not yet known)."""
        start, end, uncompressed, _, name_length = CHUNK_FIELDS.unpack_from(
            record, RECORD_HEAD.size
        )
        compression = record[RECORD_HEAD.size + CHUNK_FIELDS.size :][:name_length].decode()
        payload = memoryview(chunk_payload(record))
        first: int | None = None
        last = 0
        position = 0
        while position + RECORD_HEAD.size <= len(payload):
            opcode, length = RECORD_HEAD.unpack_from(payload, position)
            body = payload[position + RECORD_HEAD.size : position + RECORD_HEAD.size + length]
            position += RECORD_HEAD.size + length
            if opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
                self.definition(opcode, bytes(body))
            elif opcode == Opcode.MESSAGE:
                log_time = self.message(body)
                first = log_time if first is None else min(first, log_time)
                last = max(last, log_time)
        stored = len(record) - RECORD_HEAD.size - CHUNK_FIELDS.size - name_length - 8
        return ChunkIndex(
            message_start_time=start if first is None else first,
            message_end_time=end if first is None else last,
            chunk_start_offset=offset,
            chunk_length=len(record),
            message_index_offsets={},
            message_index_length=0,
            compression=compression,
            compressed_size=stored,
            uncompressed_size=uncompressed,
        )


def scan_summary(handle: Seekable, size: int) -> ScannedSummary:
    """Walk the data section of the MCAP file ``handle`` of ``size`` bytes (its records checked
    by ``guard.check_records`` first) up to the data end or footer record."""
    walk = _Walk()
    summary = walk.found.summary
    position = len(MAGIC)
    last_chunk: ChunkIndex | None = None
    while position + RECORD_HEAD.size <= size - len(MAGIC):
        handle.seek(position)
        opcode, length = RECORD_HEAD.unpack(handle.read(RECORD_HEAD.size))
        total = RECORD_HEAD.size + length
        if opcode in (Opcode.DATA_END, Opcode.FOOTER):
            break
        if opcode == Opcode.MESSAGE_INDEX and last_chunk is not None:
            head = handle.read(MESSAGE_INDEX_HEAD.size - RECORD_HEAD.size)
            channel_id = int.from_bytes(head[:2], "little")
            if not last_chunk.message_index_offsets:
                last_chunk.message_index_offsets = {}
            last_chunk.message_index_offsets[channel_id] = position
            last_chunk.message_index_length += total
        else:
            last_chunk = None
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            walk.definition(opcode, handle.read(length))
        elif opcode == Opcode.MESSAGE:
            walk.message(handle.read(MESSAGE_FIELDS.size))
            walk.found.loose = True
        elif opcode == Opcode.CHUNK:
            handle.seek(position)
            last_chunk = walk.chunk(position, handle.read(total))
            summary.chunk_indexes.append(last_chunk)
        elif opcode in (Opcode.METADATA, Opcode.ATTACHMENT):
            index = record_index(handle, position, total)
            if isinstance(index, MetadataIndex):
                summary.metadata_indexes.append(index)
            else:
                summary.attachment_indexes.append(index)
        position += total
    return walk.found


def summary_complete(summary: Summary, records: TopLevelRecords) -> bool:
    """Whether a file can be read by seeking through ``summary`` alone: no message outside a
    chunk, every chunk indexed with its message indexes, every channel those name and every
    schema the channels name repeated in the summary."""
    if records.messages or {c.chunk_start_offset for c in summary.chunk_indexes} != records.chunks:
        return False
    for index in summary.chunk_indexes:
        if index.uncompressed_size and not index.message_index_offsets:
            return False
        if not index.message_index_offsets.keys() <= summary.channels.keys():
            return False
    return all(not c.schema_id or c.schema_id in summary.schemas for c in summary.channels.values())


def add_unindexed(handle: Seekable, summary: Summary, records: TopLevelRecords) -> None:
    """Add to ``summary`` an index for each metadata and attachment record of the data section
    that it does not index."""
    indexed = {i.offset for i in summary.metadata_indexes} | {
        i.offset for i in summary.attachment_indexes
    }
    for offset, length in sorted({**records.metadata, **records.attachments}.items()):
        if offset not in indexed:
            index = record_index(handle, offset, length)
            if isinstance(index, MetadataIndex):
                summary.metadata_indexes.append(index)
            else:
                summary.attachment_indexes.append(index)
