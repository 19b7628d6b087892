"""Atomic MCAP output: written under a temporary name, renamed into place when complete."""

from __future__ import annotations

import contextlib
import io
from collections.abc import Mapping
from pathlib import Path
from typing import IO, TYPE_CHECKING

from mcap.writer import CompressionType

from peoplepose.atomicfile import AtomicOutput, atomic_replace, temporary_path
from peoplepose.errors import OutputError, RecordingError, write_failed
from peoplepose.io.filecopy import start_writeback
from peoplepose.io.mcap.chunks import FileRecords, StoredChunk
from peoplepose.io.mcap.writer import McapWriter
from peoplepose.io.messages.definitions import Encoding, schema_name, schema_text
from peoplepose.io.stored import Payload

if TYPE_CHECKING:
    from _typeshed import ReadableBuffer

PROFILE = {Encoding.CDR: "ros2", Encoding.ROS1: "ros1"}
SCHEMA_ENCODING = {Encoding.CDR: "ros2msg", Encoding.ROS1: "ros1msg"}
COMPRESSION_NAME = {
    CompressionType.LZ4: "lz4",
    CompressionType.ZSTD: "zstd",
    CompressionType.NONE: "",
}
WRITEBACK_BYTES = 4 << 20


class WritebackWriter(io.BufferedWriter):
    """A new file written through a buffer, whose data the kernel is asked to start writing to
    disk every ``WRITEBACK_BYTES``: the disk works while the run goes on, and the fsync that
    completes the output then waits on little."""

    def __init__(self, path: Path) -> None:
        super().__init__(io.FileIO(path, "wb"))
        self._written = 0
        self._started = 0

    def write(self, data: ReadableBuffer, /) -> int:
        """Write ``data``; start the writeback of the last ``WRITEBACK_BYTES`` or more."""
        count = super().write(data)
        self._written += count
        if self._written - self._started >= WRITEBACK_BYTES:
            self.flush()
            start_writeback(self.fileno(), self._started, self._written - self._started)
            self._started = self._written
        return count

    def seek(self, offset: int, whence: int = 0, /) -> int:
        """Move the write position; writeback counts from there (bytes put in place by other
        means, such as ``filecopy.copy_range``, start their own)."""
        position = super().seek(offset, whence)
        self._written = self._started = position
        return position


class AtomicMcapWriter(AtomicOutput):
    """An MCAP writer for one output file; nothing appears at ``path`` until ``close()``.

    Schemas are registered once per (name, encoding, text) and channels once per (topic,
    message encoding, schema, metadata). ``profile`` is the header's (default: the encoding's
    ROS profile). Leaving the ``with`` block by an exception removes the temporary file.
    """

    def __init__(
        self,
        path: str | Path,
        encoding: Encoding = Encoding.CDR,
        compression: CompressionType = CompressionType.ZSTD,
        profile: str | None = None,
    ) -> None:
        self.path = Path(path)
        self.encoding = encoding
        if not self.path.parent.is_dir():
            raise OutputError(self.path, "output folder does not exist")
        try:
            self._tmp = temporary_path(self.path)
            self._handle: IO[bytes] = WritebackWriter(self._tmp)
        except OSError as err:
            raise write_failed(self.path, err, "cannot write") from err
        self._writer = McapWriter(self._handle, COMPRESSION_NAME[compression])
        self._writer.start(
            profile=PROFILE[encoding] if profile is None else profile, library="peoplepose"
        )
        self._schemas: dict[tuple[str, str, bytes], int] = {}
        self._channels: dict[tuple[str, str, int, tuple[tuple[str, str], ...]], int] = {}
        self._closed = False

    def schema(self, name: str, encoding: str, data: bytes, schema_id: int | None = None) -> int:
        """The id of a schema record, registering it on first use; with ``schema_id``, the
        schema is registered under that id even if an equal one has another id."""
        key = (name, encoding, data)
        if schema_id is not None:
            if schema_id not in self._writer.schemas:
                self._writer.add_schema(name, encoding, data, schema_id)
            self._schemas.setdefault(key, schema_id)
            return schema_id
        if key not in self._schemas:
            self._schemas[key] = self._writer.add_schema(name, encoding, data)
        return self._schemas[key]

    def channel(
        self,
        topic: str,
        message_encoding: str,
        schema_id: int,
        metadata: Mapping[str, str] | None = None,
        channel_id: int | None = None,
    ) -> int:
        """The id of a channel, registering it on first use (as ``channel_id`` if given: then
        it is registered under that id even if an equal one has another id)."""
        key = (topic, message_encoding, schema_id, tuple(sorted((metadata or {}).items())))
        if channel_id is not None:
            if channel_id not in self._writer.channels:
                self._writer.add_channel(
                    topic, message_encoding, schema_id, dict(metadata or {}), channel_id
                )
            self._channels.setdefault(key, channel_id)
            return channel_id
        if key not in self._channels:
            self._channels[key] = self._writer.add_channel(
                topic, message_encoding, schema_id, dict(metadata or {})
            )
        return self._channels[key]

    def typed_channel(self, topic: str, typename: str) -> int:
        """A channel for a message type known to the package's typestore (``pkg/msg/T``)."""
        sid = self.schema(
            schema_name(typename, self.encoding),
            SCHEMA_ENCODING[self.encoding],
            schema_text(typename, self.encoding).encode(),
        )
        return self.channel(topic, self.encoding.value, sid)

    def write(
        self,
        channel_id: int,
        log_time_ns: int,
        data: Payload,
        publish_time_ns: int | None = None,
        sequence: int = 0,
    ) -> None:
        """Append one message."""
        try:
            self._writer.add_message(
                channel_id,
                log_time_ns,
                data,
                log_time_ns if publish_time_ns is None else publish_time_ns,
                sequence,
            )
        except OSError as err:
            self.abort()
            raise write_failed(self.path, err) from err

    def copy_file_records(self, records: FileRecords) -> None:
        """Append an input's metadata and attachment records as they are stored."""
        if not records or records.path is None:
            return
        try:
            with records.path.open("rb") as source:
                self._writer.copy_file_records(source, records)
        except EOFError as err:
            self.abort()
            raise RecordingError(records.path, f"a record ends past the file ({err})") from err
        except OSError as err:
            self.abort()
            raise write_failed(self.path, err) from err

    def copy_chunk(self, stored: StoredChunk) -> None:
        """Append a chunk of the input as it is stored; its channel ids must be this file's."""
        try:
            self._writer.copy_chunk(stored)
        except OSError as err:
            self.abort()
            raise write_failed(self.path, err) from err

    def close(self) -> None:
        """Finish the file and rename it into place."""
        if self._closed:
            return
        try:
            self._writer.finish()
            self._handle.close()
            atomic_replace(self._tmp, self.path)
        except OSError as err:
            self.abort()
            raise write_failed(self.path, err) from err
        self._closed = True

    def abort(self) -> None:
        """Drop the temporary file; ``path`` is left as it was."""
        if self._closed:
            return
        self._closed = True
        with contextlib.suppress(OSError):
            self._handle.close()
        self._tmp.unlink(missing_ok=True)
