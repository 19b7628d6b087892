"""Stored MCAP chunks: read one with its message indexes, split it into its messages.

``mcap.stream_reader.breakup_chunk`` reads every field through a Python data stream; this
reads each message header with one ``struct`` call, which matters when a run reads every
chunk of every recording. Schema and channel records inside a chunk are skipped (the
summary declares them); other record kinds are skipped as the specification asks.
"""

from __future__ import annotations

import contextlib
import dataclasses
import threading
import zlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple, Protocol

import lz4.frame
import zstandard
from mcap.records import AttachmentIndex, ChunkIndex, MetadataIndex

from peoplepose.errors import ChunkFormatError
from peoplepose.io.mcap.records import (
    CHUNK,
    CHUNK_DATA_LENGTH,
    CHUNK_FIELDS,
    COMPRESSIONS,
    MAX_CHUNK_BYTES,
    MESSAGE,
    MESSAGE_FIELDS,
    MESSAGE_INDEX,
    MESSAGE_INDEX_ENTRY_BYTES,
    MESSAGE_INDEX_HEAD,
    RECORD_HEAD,
)
from peoplepose.io.stored import Payload


@dataclasses.dataclass(frozen=True)
class StoredChunk:
    """A chunk record of an MCAP file, its message index records and what it holds."""

    record: bytes
    message_indexes: bytes
    index: ChunkIndex
    counts: dict[int, int]


@dataclasses.dataclass(frozen=True)
class FileRecords:
    """The metadata and attachment records of the MCAP file at ``path``, by their indexes."""

    path: Path | None = None
    metadata: tuple[MetadataIndex, ...] = ()
    attachments: tuple[AttachmentIndex, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.metadata or self.attachments)


class Seekable(Protocol):
    """What reading a stored chunk needs of a file."""

    def read(self, n: int = -1, /) -> bytes: ...

    def seek(self, offset: int, whence: int = 0, /) -> int: ...


def read_chunk_record(handle: Seekable, index: ChunkIndex) -> bytes:
    """The chunk record ``index`` points at in ``handle``."""
    handle.seek(index.chunk_start_offset)
    record = handle.read(index.chunk_length)
    if len(record) != index.chunk_length:
        raise EOFError(f"chunk at {index.chunk_start_offset} runs past the end of the file")
    return record


@contextlib.contextmanager
def chunk_at(offset: int) -> Iterator[None]:
    """Name the chunk's file ``offset`` in a ChunkFormatError raised while it is parsed."""
    try:
        yield
    except ChunkFormatError as err:
        raise ChunkFormatError(f"chunk at offset {offset}: {err}") from err


def read_chunk_messages(handle: Seekable, index: ChunkIndex) -> list[ChunkMessage]:
    """The messages of the chunk ``index`` points at in ``handle`` (``chunk_messages``)."""
    with chunk_at(index.chunk_start_offset):
        return chunk_messages(read_chunk_record(handle, index))


def read_chunk_bytes(handle: Seekable, index: ChunkIndex) -> tuple[bytes, bytes]:
    """The chunk record ``index`` points at in ``handle``, and its message index records."""
    record = read_chunk_record(handle, index)
    indexes = read_message_indexes(handle, index)
    if len(indexes) != index.message_index_length:
        raise EOFError(f"chunk at {index.chunk_start_offset} runs past the end of the file")
    return record, indexes


def chunk_run_end(index: ChunkIndex) -> int:
    """The file offset just past a chunk record and its message index records."""
    end = index.chunk_start_offset + index.chunk_length
    if index.message_index_offsets:
        end = max(end, min(index.message_index_offsets.values()) + index.message_index_length)
    return end


def read_message_indexes(handle: Seekable, index: ChunkIndex) -> bytes:
    """The message index records that follow the chunk ``index`` points at."""
    if not index.message_index_offsets:
        return b""
    handle.seek(min(index.message_index_offsets.values()))
    indexes = handle.read(index.message_index_length)
    if len(indexes) != index.message_index_length:
        raise EOFError(
            f"message indexes of the chunk at {index.chunk_start_offset} run past the end"
        )
    return indexes


def message_index_records(indexes: Payload) -> Iterator[tuple[int, int, int]]:
    """(channel id, offset of its entries, their bytes) of each message index record in
    ``indexes`` (a chunk's), up to the first record of another kind; an entry is a log time
    and an offset, 8 bytes each."""
    position = 0
    while position + MESSAGE_INDEX_HEAD.size <= len(indexes):
        opcode, length, channel_id, size = MESSAGE_INDEX_HEAD.unpack_from(indexes, position)
        if opcode != MESSAGE_INDEX:
            break
        yield channel_id, position + MESSAGE_INDEX_HEAD.size, size
        position += RECORD_HEAD.size + length


def index_counts(indexes: Payload) -> dict[int, int]:
    """Messages per channel id, counted from a chunk's message index records."""
    counts: dict[int, int] = {}
    for channel_id, _, size in message_index_records(indexes):
        counts[channel_id] = counts.get(channel_id, 0) + size // MESSAGE_INDEX_ENTRY_BYTES
    return counts


class ChunkMessage(NamedTuple):
    """One message record of a chunk."""

    channel_id: int
    log_time: int
    publish_time: int
    data: memoryview
    sequence: int = 0


_THREAD = threading.local()


def _zstd() -> zstandard.ZstdDecompressor:
    """This thread's zstd decompressor (reused: making one costs 16 us; not thread-safe)."""
    found: zstandard.ZstdDecompressor | None = getattr(_THREAD, "zstd", None)
    if found is None:
        found = _THREAD.zstd = zstandard.ZstdDecompressor()
    return found


class StoredData(NamedTuple):
    """What a chunk record holds: its compression, uncompressed size and CRC (0: not set),
    and its stored bytes."""

    compression: str
    uncompressed_size: int
    uncompressed_crc: int
    data: memoryview


def _stored_data(record: Payload) -> StoredData:
    """A chunk record's compression, uncompressed size and CRC, and its stored bytes."""
    if len(record) < RECORD_HEAD.size + CHUNK_FIELDS.size or record[0] != CHUNK:
        raise ChunkFormatError("not a chunk record")
    _, _, uncompressed_size, crc, name_length = CHUNK_FIELDS.unpack_from(record, RECORD_HEAD.size)
    position = RECORD_HEAD.size + CHUNK_FIELDS.size
    compression = bytes(record[position : position + name_length]).decode("utf-8", "replace")
    position += name_length
    if position + CHUNK_DATA_LENGTH.size > len(record):
        raise ChunkFormatError("chunk record ends inside its header")
    (stored,) = CHUNK_DATA_LENGTH.unpack_from(record, position)
    position += CHUNK_DATA_LENGTH.size
    if position + stored > len(record):
        raise ChunkFormatError(f"chunk claims {stored} stored bytes, the record has fewer")
    if uncompressed_size > MAX_CHUNK_BYTES:
        raise ChunkFormatError(f"chunk claims {uncompressed_size} uncompressed bytes")
    if compression not in COMPRESSIONS:
        raise ChunkFormatError(f"unknown chunk compression {compression!r}")
    data = memoryview(record)[position : position + stored]
    return StoredData(compression, uncompressed_size, crc, data)


LoadedChunk = tuple[bytes, bytes, list[ChunkMessage]]
"""A chunk record as stored, its message index records, and its messages."""


def load_chunk(handle: Seekable, index: ChunkIndex) -> LoadedChunk:
    """The chunk record ``index`` points at, its message indexes and its messages."""
    record, indexes = read_chunk_bytes(handle, index)
    with chunk_at(index.chunk_start_offset):
        return record, indexes, chunk_messages(record)


def _check_size(decompressed: int, uncompressed_size: int) -> None:
    if decompressed != uncompressed_size:
        msg = f"chunk decompresses to {decompressed} bytes, its header says {uncompressed_size}"
        raise ChunkFormatError(msg)


def _check_crc(crc: int, stored_crc: int) -> None:
    """A CRC-32 of a chunk's decompressed records must be the one its header sets (0: none)."""
    if stored_crc and crc != stored_crc:
        msg = f"CRC mismatch: the records' CRC-32 is {crc:#010x}, the chunk says {stored_crc:#010x}"
        raise ChunkFormatError(msg)


def chunk_payload(record: Payload) -> bytes:
    """The decompressed records of a chunk record (opcode and length included), its size and
    CRC checked against its header."""
    compression, uncompressed_size, stored_crc, data = _stored_data(record)
    if compression == "zstd":
        payload = _zstd().decompress(data, max_output_size=uncompressed_size)
    elif compression == "lz4":
        try:
            payload = lz4.frame.decompress(data)
        except RuntimeError as err:  # what lz4.frame raises on a corrupt frame
            raise ChunkFormatError(f"lz4 chunk cannot be decompressed ({err})") from err
    else:
        payload = bytes(data)
    _check_size(len(payload), uncompressed_size)
    if stored_crc:
        _check_crc(zlib.crc32(payload), stored_crc)
    return payload


def _messages_in(
    payload: memoryview, position: int, partial: bool
) -> tuple[list[ChunkMessage], int]:
    """The message records of ``payload`` from ``position`` on (their data views into it),
    and where the walk stopped; with ``partial`` a record that the data so far cuts short ends
    the walk, else it is an error."""
    found: list[ChunkMessage] = []
    end = len(payload)
    header, message = RECORD_HEAD, MESSAGE_FIELDS
    while position < end:
        if position + header.size > end:
            if partial:
                break
            raise ChunkFormatError(f"chunk data ends inside a record header at {position}")
        opcode, length = header.unpack_from(payload, position)
        body = position + header.size
        if body + length > end:
            if partial:
                break
            raise ChunkFormatError(f"a record at {position} runs past the chunk")
        position = body + length
        if opcode != MESSAGE:
            continue
        if length < message.size:
            raise ChunkFormatError(f"message record of {length} bytes at {body - header.size}")
        channel_id, sequence, log_time, publish_time = message.unpack_from(payload, body)
        data = payload[body + message.size : position]
        found.append(ChunkMessage(channel_id, log_time, publish_time, data, sequence))
    return found, position


def chunk_messages(record: Payload) -> list[ChunkMessage]:
    """The message records of a stored chunk record, in stored order; their data are views
    into one decompressed buffer."""
    return _messages_in(memoryview(chunk_payload(record)), 0, partial=False)[0]


def _pieces(compression: str, stored: memoryview) -> Callable[[int], bytes]:
    """A function giving the next at most ``n`` decompressed bytes of ``stored`` (b"" at the
    end): the output is bounded whatever the stored bytes claim."""
    if compression == "zstd":
        return zstandard.ZstdDecompressor().stream_reader(stored).read
    if compression == "lz4":
        decompressor = lz4.frame.LZ4FrameDecompressor()
        pending = [stored]

        def lz4_piece(n: int) -> bytes:
            data = pending.pop() if pending else b""
            try:
                return b"" if decompressor.eof else decompressor.decompress(data, max_length=n)
            except RuntimeError as err:  # what lz4.frame raises on a corrupt frame
                raise ChunkFormatError(f"lz4 chunk cannot be decompressed ({err})") from err

        return lz4_piece
    position = [0]

    def plain_piece(n: int) -> bytes:
        start = position[0]
        position[0] = min(start + n, len(stored))
        return bytes(stored[start : position[0]])

    return plain_piece


def chunk_prefix(
    record: Payload, enough: Callable[[list[ChunkMessage]], bool], step: int = 128 << 10
) -> list[ChunkMessage]:
    """The messages of a stored chunk from its start until ``enough`` accepts them (or all),
    decompressed ``step`` bytes at a time and no further (a plan reads a recording's first
    images and no more); their data are copies, the buffer growing as it is read. The CRC is
    checked when the whole chunk is read (a prefix alone cannot be)."""
    compression, uncompressed_size, stored_crc, stored = _stored_data(record)
    more = _pieces(compression, stored)
    out = bytearray()
    walked = crc = 0
    found: list[ChunkMessage] = []
    while not enough(found):
        piece = more(step)
        if not piece:
            _check_crc(crc, stored_crc)
            break
        crc = zlib.crc32(piece, crc)
        out += piece
        if len(out) > uncompressed_size:
            _check_size(len(out), uncompressed_size)
        views, walked = _messages_in(memoryview(out), walked, partial=True)
        found += [m._replace(data=memoryview(bytes(m.data))) for m in views]
        del views  # release the views, so that the buffer can grow
    return found
