"""Refuse an MCAP file whose records claim more bytes than it holds or than memory allows.

The mcap library allocates what a record claims before it reads: a chunk's
``uncompressed_size`` (or the content size in its zstd / lz4 frame header) and every
length field it meets. ``check_records`` walks the top-level records once at open and
checks each claim against the file size and ``MAX_CHUNK_BYTES``; ``BoundedFile`` caps
every read at what is left of the file, so a lying length inside a record cannot make the
library allocate more than the file holds.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import lz4.frame
import zstandard
from mcap.opcode import Opcode

from peoplepose.errors import RecordingError
from peoplepose.io.mcap.records import (
    CHUNK_DATA_LENGTH,
    CHUNK_FIELDS,
    COMPRESSIONS,
    MAGIC,
    MAX_CHUNK_BYTES,
    RECORD_HEAD,
)

MAGIC_SIZE = len(MAGIC)
_FRAME_HEAD = 32
_LZ4_STEP = 4 * 2**20


class BoundedFile:
    """A read-only view of a file whose reads never ask for more than is left in it.

    It keeps the read position itself (a buffered file's ``tell`` is a system call), so it
    must be the handle's only user from its creation on.
    """

    def __init__(self, handle: IO[bytes], size: int) -> None:
        self._handle = handle
        self._size = size
        self._position = handle.tell()

    def read(self, n: int = -1) -> bytes:
        """At most ``n`` bytes, and never more than remain."""
        left = max(0, self._size - self._position)
        data = self._handle.read(left if n is None or n < 0 else min(n, left))
        self._position += len(data)
        return data

    def seek(self, offset: int, whence: int = 0) -> int:
        """Move the read position."""
        self._position = self._handle.seek(offset, whence)
        return self._position

    def tell(self) -> int:
        """The read position."""
        return self._position

    def seekable(self) -> bool:
        """Always: the view is over a regular file."""
        return True


class PositionalFile:
    """A read-only view of a file descriptor read with ``os.pread``: it keeps its own position
    and leaves the descriptor's offset alone, so it may read in another thread beside the
    file's other readers. Reads never ask for more than is left of ``size`` bytes."""

    def __init__(self, fd: int, size: int) -> None:
        self._fd = fd
        self._size = size
        self._position = 0

    def read(self, n: int = -1, /) -> bytes:
        """At most ``n`` bytes from the position on, and never more than remain."""
        left = max(0, self._size - self._position)
        data = os.pread(self._fd, left if n < 0 else min(n, left), self._position)
        self._position += len(data)
        return data

    def seek(self, offset: int, whence: int = os.SEEK_SET, /) -> int:
        """Move the read position (from the start, the position or the end)."""
        base = {os.SEEK_SET: 0, os.SEEK_CUR: self._position, os.SEEK_END: self._size}[whence]
        if base + offset < 0:
            raise ValueError(f"negative seek position {base + offset}")
        self._position = base + offset
        return self._position


def _frame_content_size(compression: str, head: bytes) -> int | None:
    """The decompressed size a zstd / lz4 frame header declares, None when it declares none."""
    try:
        if compression == "zstd":
            size = int(zstandard.get_frame_parameters(head).content_size)
            return None if size == zstandard.CONTENTSIZE_UNKNOWN else size
        info = lz4.frame.get_frame_info(head)
    except (zstandard.ZstdError, RuntimeError, ValueError) as err:
        raise ValueError(f"bad {compression} frame header ({err})") from err
    size = int(info["content_size"])
    return size or None


def _lz4_fits(data: bytes, limit: int) -> bool:
    """Whether an lz4 frame without a declared size decompresses to at most ``limit`` bytes."""
    decompressor = lz4.frame.LZ4FrameDecompressor()
    total = len(decompressor.decompress(data, max_length=_LZ4_STEP))
    while not decompressor.eof and total <= limit:
        piece = decompressor.decompress(b"", max_length=_LZ4_STEP)
        if not piece:
            break
        total += len(piece)
    return total <= limit


def _check_chunk(handle: IO[bytes], offset: int, length: int) -> str | None:
    """What is wrong with the chunk record at ``offset`` (None: nothing)."""
    handle.seek(offset + RECORD_HEAD.size)
    head = handle.read(CHUNK_FIELDS.size)
    if len(head) < CHUNK_FIELDS.size:
        return "chunk record is cut short"
    _, _, uncompressed, _, name_len = CHUNK_FIELDS.unpack(head)
    fields = CHUNK_FIELDS.size + name_len + CHUNK_DATA_LENGTH.size
    if fields > length:
        return f"chunk compression name claims {name_len} bytes"
    compression = handle.read(name_len).decode("utf-8", "replace")
    (data_len,) = CHUNK_DATA_LENGTH.unpack(handle.read(CHUNK_DATA_LENGTH.size))
    if compression not in COMPRESSIONS:
        return f"chunk compression {compression!r} is unknown"
    if fields + data_len > length:
        return f"chunk data claims {data_len} bytes, more than its record holds"
    if uncompressed > MAX_CHUNK_BYTES:
        return f"chunk claims {uncompressed} uncompressed bytes, over the 512 MiB limit"
    if not compression:
        return (
            None
            if data_len == uncompressed or uncompressed == 0
            else (f"uncompressed chunk holds {data_len} bytes but claims {uncompressed}")
        )
    frame = handle.read(min(data_len, _FRAME_HEAD))
    try:
        declared = _frame_content_size(compression, frame)
    except ValueError as err:
        return f"chunk {err}"
    if declared is not None and declared > MAX_CHUNK_BYTES:
        return f"{compression} chunk frame claims {declared} bytes, over the 512 MiB limit"
    if declared is None and compression == "lz4":
        handle.seek(offset + RECORD_HEAD.size + fields)
        try:
            fits = _lz4_fits(handle.read(data_len), MAX_CHUNK_BYTES)
        except RuntimeError as err:
            return f"lz4 chunk cannot be decompressed ({err})"
        if not fits:
            return "lz4 chunk decompresses to more than the 512 MiB limit"
    return None


@dataclass
class TopLevelRecords:
    """Where a file's chunks are, and its metadata and attachment records with their lengths
    (opcode and length prefix included, as an MCAP summary index gives them); ``messages``
    counts the message records outside chunks."""

    chunks: set[int] = field(default_factory=set)
    metadata: dict[int, int] = field(default_factory=dict)
    attachments: dict[int, int] = field(default_factory=dict)
    messages: int = 0


def check_records(handle: IO[bytes], path: Path, size: int) -> TopLevelRecords:
    """Walk the top-level records, refusing any false claim; say where they are."""
    found = TopLevelRecords()
    pos = MAGIC_SIZE
    end = size - MAGIC_SIZE
    while True:
        if pos + RECORD_HEAD.size > end:
            raise RecordingError(path, f"truncated MCAP: no footer record before offset {pos}")
        handle.seek(pos)
        opcode, length = RECORD_HEAD.unpack(handle.read(RECORD_HEAD.size))
        if pos + RECORD_HEAD.size + length > end:
            msg = f"record at offset {pos} claims {length} bytes, past the end of the file"
            raise RecordingError(path, msg)
        if opcode == Opcode.CHUNK:
            problem = _check_chunk(handle, pos, length)
            if problem is not None:
                raise RecordingError(path, f"{problem} (chunk at offset {pos})")
            found.chunks.add(pos)
        elif opcode == Opcode.METADATA:
            found.metadata[pos] = RECORD_HEAD.size + length
        elif opcode == Opcode.ATTACHMENT:
            found.attachments[pos] = RECORD_HEAD.size + length
        elif opcode == Opcode.MESSAGE:
            found.messages += 1
        elif opcode == Opcode.FOOTER:
            return found
        pos += RECORD_HEAD.size + length
