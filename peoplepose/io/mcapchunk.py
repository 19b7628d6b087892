"""Split a stored MCAP chunk record into its messages in one pass over the decompressed bytes.

``mcap.stream_reader.breakup_chunk`` reads every field through a Python data stream; this
reads each message header with one ``struct`` call, which matters when a run reads every
chunk of every recording. Schema and channel records inside a chunk are skipped (the
summary declares them); other record kinds are skipped as the specification asks.
"""

from __future__ import annotations

import struct
import threading
from typing import NamedTuple

import lz4.frame
import zstandard
from mcap.opcode import Opcode

from peoplepose.io.mcapcheck import CHUNK, CHUNK_HEAD, MAX_CHUNK_BYTES

MESSAGE_OPCODE = int(Opcode.MESSAGE)

_RECORD = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")


class ChunkFormatError(ValueError):
    """A stored chunk record that does not parse."""


class ChunkMessage(NamedTuple):
    """One message record of a chunk."""

    channel_id: int
    log_time: int
    publish_time: int
    data: memoryview


_THREAD = threading.local()


def _zstd() -> zstandard.ZstdDecompressor:
    """This thread's zstd decompressor (reused: making one costs 16 us; not thread-safe)."""
    found: zstandard.ZstdDecompressor | None = getattr(_THREAD, "zstd", None)
    if found is None:
        found = _THREAD.zstd = zstandard.ZstdDecompressor()
    return found


def chunk_payload(record: bytes) -> bytes:
    """The decompressed records of a chunk record (opcode and length included)."""
    if len(record) < _RECORD.size + CHUNK_HEAD.size or record[0] != CHUNK:
        raise ChunkFormatError("not a chunk record")
    _, _, uncompressed_size, _, name_length = CHUNK_HEAD.unpack_from(record, _RECORD.size)
    position = _RECORD.size + CHUNK_HEAD.size
    compression = record[position : position + name_length].decode("utf-8", "replace")
    position += name_length
    if position + 8 > len(record):
        raise ChunkFormatError("chunk record ends inside its header")
    (stored,) = struct.unpack_from("<Q", record, position)
    position += 8
    if position + stored > len(record):
        raise ChunkFormatError(f"chunk claims {stored} stored bytes, the record has fewer")
    if uncompressed_size > MAX_CHUNK_BYTES:
        raise ChunkFormatError(f"chunk claims {uncompressed_size} uncompressed bytes")
    data = memoryview(record)[position : position + stored]
    if compression == "zstd":
        payload = _zstd().decompress(data, max_output_size=uncompressed_size)
    elif compression == "lz4":
        payload = lz4.frame.decompress(data)
    elif compression == "":
        payload = bytes(data)
    else:
        raise ChunkFormatError(f"unknown chunk compression {compression!r}")
    if len(payload) != uncompressed_size:
        msg = f"chunk decompresses to {len(payload)} bytes, its header says {uncompressed_size}"
        raise ChunkFormatError(msg)
    return payload


def chunk_messages(record: bytes) -> list[ChunkMessage]:
    """The message records of a stored chunk record, in stored order; their data are views
    into one decompressed buffer."""
    payload = memoryview(chunk_payload(record))
    found: list[ChunkMessage] = []
    position, end = 0, len(payload)
    header, message = _RECORD, _MESSAGE
    while position < end:
        if position + header.size > end:
            raise ChunkFormatError(f"chunk data ends inside a record header at {position}")
        opcode, length = header.unpack_from(payload, position)
        body = position + header.size
        position = body + length
        if position > end:
            raise ChunkFormatError(f"a record at {body - header.size} runs past the chunk")
        if opcode != MESSAGE_OPCODE:
            continue
        if length < message.size:
            raise ChunkFormatError(f"message record of {length} bytes at {body - header.size}")
        channel_id, _, log_time, publish_time = message.unpack_from(payload, body)
        data = payload[body + message.size : position]
        found.append(ChunkMessage(channel_id, log_time, publish_time, data))
    return found
