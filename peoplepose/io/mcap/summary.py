"""Read an MCAP file's header and summary section, the summary in one read and its chunk
indexes with one struct call each.

``SeekingReader.get_summary`` reads every field through a Python data stream over the file:
about 30 reads per chunk index, which is most of opening a long recording (and a sliced run
opens it once per slice). This reads the section into memory, parses the chunk indexes, the
numerous records, with ``struct``, and leaves the few others to the ``mcap`` record readers.
The result is the same ``mcap.summary.Summary``. A record or length that runs past the section
raises ValueError or struct.error. A file whose footer points at no summary gives None: such a
file is read by a scan of its data section (``mcap.scan``).
"""

from __future__ import annotations

import io
from collections.abc import Callable

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    AttachmentIndex,
    Channel,
    ChunkIndex,
    Header,
    McapRecord,
    MetadataIndex,
    Schema,
    Statistics,
)
from mcap.summary import Summary

from peoplepose.io.mcap.chunks import Seekable
from peoplepose.io.mcap.records import (
    CHUNK_INDEX_HEAD,
    CHUNK_INDEX_OFFSET,
    CHUNK_INDEX_SIZES,
    CHUNK_INDEX_TAIL,
    FOOTER,
    MAGIC,
    RECORD_HEAD,
)

MAGIC_SIZE = len(MAGIC)
_READERS: dict[int, Callable[[ReadDataStream], McapRecord]] = {
    Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read,
    Opcode.STATISTICS: Statistics.read,
    Opcode.ATTACHMENT_INDEX: AttachmentIndex.read,
    Opcode.METADATA_INDEX: MetadataIndex.read,
}


def read_header(handle: Seekable) -> Header:
    """The header record, the first after the magic; ValueError when there is none."""
    handle.seek(MAGIC_SIZE)
    opcode, length = RECORD_HEAD.unpack(handle.read(RECORD_HEAD.size))
    if opcode != Opcode.HEADER:
        raise ValueError(f"the first record is of opcode {opcode:#04x}, not a header")
    header: Header = Header.read(ReadDataStream(io.BytesIO(handle.read(length))))
    return header


def read_summary(handle: Seekable, size: int) -> Summary | None:
    """The summary section of the MCAP file ``handle`` of ``size`` bytes; None without one."""
    footer_start = size - MAGIC_SIZE - FOOTER.size
    if footer_start < MAGIC_SIZE:
        raise ValueError(f"file of {size} bytes is too short for a footer")
    handle.seek(footer_start)
    opcode, _, summary_start, _, _ = FOOTER.unpack(handle.read(FOOTER.size))
    if opcode != Opcode.FOOTER:
        raise ValueError("no footer record before the closing magic")
    if summary_start == 0:
        return None
    if not MAGIC_SIZE <= summary_start <= footer_start:
        raise ValueError(f"the footer puts the summary at {summary_start}, outside the file")
    handle.seek(summary_start)
    return parse_summary(handle.read(footer_start - summary_start))


def parse_summary(section: bytes) -> Summary:
    """The records of a summary section (its bytes up to the footer)."""
    summary = Summary()
    position = 0
    while position < len(section):
        opcode, length = RECORD_HEAD.unpack_from(section, position)
        body = position + RECORD_HEAD.size
        position = body + length
        if position > len(section):
            raise ValueError(f"a summary record at {body - RECORD_HEAD.size} runs past the section")
        if opcode == Opcode.CHUNK_INDEX:
            summary.chunk_indexes.append(_chunk_index(section, body, position))
            continue
        reader = _READERS.get(opcode)
        if reader is None:  # summary offsets, and kinds the specification may add
            continue
        record = reader(ReadDataStream(io.BytesIO(section[body:position])))
        if isinstance(record, Schema):
            summary.schemas[record.id] = record
        elif isinstance(record, Channel):
            summary.channels[record.id] = record
        elif isinstance(record, Statistics):
            summary.statistics = record
        elif isinstance(record, AttachmentIndex):
            summary.attachment_indexes.append(record)
        elif isinstance(record, MetadataIndex):
            summary.metadata_indexes.append(record)
    return summary


def _chunk_index(section: bytes, start: int, end: int) -> ChunkIndex:
    """One chunk index record whose body is ``section[start:end]``."""
    first, last, offset, length, offsets_bytes = CHUNK_INDEX_HEAD.unpack_from(section, start)
    if offsets_bytes % CHUNK_INDEX_OFFSET.size:
        raise ValueError(f"chunk index at {start - RECORD_HEAD.size}: {offsets_bytes} offset bytes")
    position = start + CHUNK_INDEX_HEAD.size
    offsets = {}
    for _ in range(offsets_bytes // CHUNK_INDEX_OFFSET.size):
        channel_id, index_offset = CHUNK_INDEX_OFFSET.unpack_from(section, position)
        offsets[channel_id] = index_offset
        position += CHUNK_INDEX_OFFSET.size
    index_length, name_length = CHUNK_INDEX_TAIL.unpack_from(section, position)
    position += CHUNK_INDEX_TAIL.size
    compression = str(section[position : position + name_length], "utf-8")
    compressed, uncompressed = CHUNK_INDEX_SIZES.unpack_from(section, position + name_length)
    if position + name_length + CHUNK_INDEX_SIZES.size > end:
        raise ValueError(f"chunk index at {start - RECORD_HEAD.size} runs past its record")
    return ChunkIndex(
        message_start_time=first,
        message_end_time=last,
        chunk_start_offset=offset,
        chunk_length=length,
        message_index_offsets=offsets,
        message_index_length=index_length,
        compression=compression,
        compressed_size=compressed,
        uncompressed_size=uncompressed,
    )
