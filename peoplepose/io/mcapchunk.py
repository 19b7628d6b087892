"""Split a stored MCAP chunk record into its messages in one pass over the decompressed bytes.

``mcap.stream_reader.breakup_chunk`` reads every field through a Python data stream; this
reads each message header with one ``struct`` call, which matters when a run reads every
chunk of every recording. Schema and channel records inside a chunk are skipped (the
summary declares them); other record kinds are skipped as the specification asks.
"""

from __future__ import annotations

import struct
import threading
from collections.abc import Callable
from typing import NamedTuple

import lz4.frame
import zstandard
from mcap.opcode import Opcode

from peoplepose.errors import ChunkFormatError
from peoplepose.io.mcapcheck import CHUNK, CHUNK_HEAD, MAX_CHUNK_BYTES, RECORD_HEAD
from peoplepose.io.raw import Payload

MESSAGE_OPCODE = int(Opcode.MESSAGE)

_MESSAGE = struct.Struct("<HIQQ")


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


def _stored_data(record: Payload) -> tuple[str, int, memoryview]:
    """A chunk record's compression, its uncompressed size and its stored bytes."""
    if len(record) < RECORD_HEAD.size + CHUNK_HEAD.size or record[0] != CHUNK:
        raise ChunkFormatError("not a chunk record")
    _, _, uncompressed_size, _, name_length = CHUNK_HEAD.unpack_from(record, RECORD_HEAD.size)
    position = RECORD_HEAD.size + CHUNK_HEAD.size
    compression = bytes(record[position : position + name_length]).decode("utf-8", "replace")
    position += name_length
    if position + 8 > len(record):
        raise ChunkFormatError("chunk record ends inside its header")
    (stored,) = struct.unpack_from("<Q", record, position)
    position += 8
    if position + stored > len(record):
        raise ChunkFormatError(f"chunk claims {stored} stored bytes, the record has fewer")
    if uncompressed_size > MAX_CHUNK_BYTES:
        raise ChunkFormatError(f"chunk claims {uncompressed_size} uncompressed bytes")
    if compression not in ("zstd", "lz4", ""):
        raise ChunkFormatError(f"unknown chunk compression {compression!r}")
    return compression, uncompressed_size, memoryview(record)[position : position + stored]


def _check_size(decompressed: int, uncompressed_size: int) -> None:
    if decompressed != uncompressed_size:
        msg = f"chunk decompresses to {decompressed} bytes, its header says {uncompressed_size}"
        raise ChunkFormatError(msg)


def chunk_payload(record: Payload) -> bytes:
    """The decompressed records of a chunk record (opcode and length included)."""
    compression, uncompressed_size, data = _stored_data(record)
    if compression == "zstd":
        payload = _zstd().decompress(data, max_output_size=uncompressed_size)
    elif compression == "lz4":
        payload = lz4.frame.decompress(data)
    else:
        payload = bytes(data)
    _check_size(len(payload), uncompressed_size)
    return payload


def _messages_in(
    payload: memoryview, position: int, partial: bool
) -> tuple[list[ChunkMessage], int]:
    """The message records of ``payload`` from ``position`` on (their data views into it),
    and where the walk stopped; with ``partial`` a record that the data so far cuts short ends
    the walk, else it is an error."""
    found: list[ChunkMessage] = []
    end = len(payload)
    header, message = RECORD_HEAD, _MESSAGE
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
        if opcode != MESSAGE_OPCODE:
            continue
        if length < message.size:
            raise ChunkFormatError(f"message record of {length} bytes at {body - header.size}")
        channel_id, _, log_time, publish_time = message.unpack_from(payload, body)
        data = payload[body + message.size : position]
        found.append(ChunkMessage(channel_id, log_time, publish_time, data))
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
            return b"" if decompressor.eof else decompressor.decompress(data, max_length=n)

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
    images and no more); their data are copies, the buffer growing as it is read."""
    compression, uncompressed_size, stored = _stored_data(record)
    more = _pieces(compression, stored)
    out = bytearray()
    walked = 0
    found: list[ChunkMessage] = []
    while not enough(found):
        piece = more(step)
        if not piece:
            break
        out += piece
        if len(out) > uncompressed_size:
            _check_size(len(out), uncompressed_size)
        views, walked = _messages_in(memoryview(out), walked, partial=True)
        found += [m._replace(data=memoryview(bytes(m.data))) for m in views]
        del views  # release the views, so that the buffer can grow
    return found
