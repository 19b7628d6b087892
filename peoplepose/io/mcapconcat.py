"""Put MCAP files that cover consecutive time ranges one after another, chunks copied as stored.

Nothing is decompressed or compressed again: each part's chunk records and message indexes
are copied byte for byte, and one summary (schemas, channels, statistics, chunk indexes) is
written for the whole. The parts must give each channel and schema id the same meaning.
"""

from __future__ import annotations

import struct
import zlib
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import (
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.summary import Summary

from peoplepose.errors import OutputError, RecordingError
from peoplepose.io.mcapout import atomic_replace, temporary_path

MAGIC = b"\x89MCAP0\r\n"
COPY_BYTES = 1 << 22


class IncompatiblePartsError(RecordingError):
    """The parts give one channel or schema id different meanings."""


def _summary(path: Path, handle: IO[bytes]) -> tuple[Header, Summary]:
    try:
        reader = SeekingReader(handle)
        summary = reader.get_summary()
        header = reader.get_header()
    except Exception as err:
        raise RecordingError(path, f"slice part cannot be read: {err}") from err
    if summary is None or summary.statistics is None:
        raise RecordingError(path, "slice part has no summary or statistics")
    return header, summary


def _merge(table: dict[int, Any], part: dict[int, Any], path: Path) -> None:
    """Add a part's schemas (or channels) to ``table``; an id must keep its meaning."""
    for key, record in part.items():
        if table.setdefault(key, record) != record:
            msg = f"id {key} is {record} here but {table[key]} in an earlier part"
            raise IncompatiblePartsError(path, msg)


def _emit(builder: RecordBuilder, out: IO[bytes]) -> None:
    """Write the records gathered in ``builder`` to ``out`` and empty it."""
    out.write(builder.end())  # type: ignore[no-untyped-call]


def _copy(src: IO[bytes], dst: IO[bytes], offset: int, length: int) -> None:
    src.seek(offset)
    while length > 0:
        block = src.read(min(length, COPY_BYTES))
        if not block:
            raise OSError("part ended early")
        dst.write(block)
        length -= len(block)


def _group(
    builder: RecordBuilder, start: int, opcode: Opcode, records: Sequence[McapRecord]
) -> SummaryOffset:
    begin = builder.count
    for record in records:
        record.write(builder)
    return SummaryOffset(
        group_opcode=opcode, group_start=start + begin, group_length=builder.count - begin
    )


def _write_summary(
    out: IO[bytes],
    schemas: dict[int, Schema],
    channels: dict[int, Channel],
    statistics: Statistics,
    chunks: list[ChunkIndex],
) -> None:
    builder = RecordBuilder()
    DataEnd(0).write(builder)
    _emit(builder, out)
    start = out.tell()
    groups = [
        _group(builder, start, Opcode.SCHEMA, list(schemas.values())),
        _group(builder, start, Opcode.CHANNEL, list(channels.values())),
        _group(builder, start, Opcode.STATISTICS, [statistics]),
        _group(builder, start, Opcode.CHUNK_INDEX, chunks),
    ]
    offsets_start = start + builder.count
    for group in groups:
        group.write(builder)
    summary: bytes = builder.end()  # type: ignore[no-untyped-call]
    crc = zlib.crc32(summary)
    crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, start, offsets_start), crc)
    out.write(summary)
    Footer(summary_start=start, summary_offset_start=offsets_start, summary_crc=crc).write(builder)
    _emit(builder, out)
    out.write(MAGIC)


def concat_chunks(files: Sequence[Path], out: Path) -> Path:
    """Write ``out`` from ``files`` in order; raises IncompatiblePartsError when ids disagree."""
    tmp = temporary_path(out)
    try:
        with tmp.open("wb") as dst:
            _concat(files, dst)
        atomic_replace(tmp, out)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{out}: write failed: {err.strerror or err}") from err
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out


def _concat(files: Sequence[Path], dst: IO[bytes]) -> None:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: defaultdict[int, int] = defaultdict(int)
    chunks: list[ChunkIndex] = []
    parts: list[Statistics] = []
    for number, path in enumerate(files):
        with path.open("rb") as src:
            header, summary = _summary(path, src)
            if number == 0:
                dst.write(MAGIC)
                builder = RecordBuilder()
                header.write(builder)
                _emit(builder, dst)
            _merge(schemas, summary.schemas, path)
            _merge(channels, summary.channels, path)
            assert summary.statistics is not None
            parts.append(summary.statistics)
            for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
                chunks.append(_copy_chunk(src, dst, index))
    used = [stats for stats in parts if stats.message_count]
    for stats in used:
        for channel, count in stats.channel_message_counts.items():
            counts[channel] += count
    statistics = Statistics(
        message_count=sum(stats.message_count for stats in used),
        schema_count=len(schemas),
        channel_count=len(channels),
        attachment_count=0,
        metadata_count=0,
        chunk_count=len(chunks),
        message_start_time=min((stats.message_start_time for stats in used), default=0),
        message_end_time=max((stats.message_end_time for stats in used), default=0),
        channel_message_counts=dict(counts),
    )
    _write_summary(dst, schemas, channels, statistics, chunks)


def _copy_chunk(src: IO[bytes], dst: IO[bytes], index: ChunkIndex) -> ChunkIndex:
    """Copy one chunk record and its message indexes; their index at the new offsets."""
    start = dst.tell()
    _copy(src, dst, index.chunk_start_offset, index.chunk_length)
    offsets = index.message_index_offsets
    moved: dict[int, int] = {}
    if offsets:
        first = min(offsets.values())
        index_start = dst.tell()
        _copy(src, dst, first, index.message_index_length)
        moved = {cid: index_start + offset - first for cid, offset in offsets.items()}
    return ChunkIndex(
        message_start_time=index.message_start_time,
        message_end_time=index.message_end_time,
        chunk_start_offset=start,
        chunk_length=index.chunk_length,
        message_index_offsets=moved,
        message_index_length=index.message_index_length if offsets else 0,
        compression=index.compression,
        compressed_size=index.compressed_size,
        uncompressed_size=index.uncompressed_size,
    )
