"""Raw access to each recording format: topics, per-topic log times, and stored messages.

A source knows nothing of images or roles; ``open_source`` picks the format from the
file's own bytes (MCAP magic, ``#ROSBAG V2.0``, a folder with ``metadata.yaml``).
"""

from __future__ import annotations

import contextlib
import heapq
import itertools
import logging
import os
import struct
from collections.abc import Callable, Collection, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Protocol, TypeVar

import numpy as np
import numpy.typing as npt
from mcap.reader import SeekingReader
from mcap.records import AttachmentIndex, ChunkIndex, MetadataIndex
from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.typesys.msg import denormalize_msgtype, normalize_msgtype

from peoplepose.errors import PeopleposeError, RecordingError
from peoplepose.io.mcapcheck import BoundedFile, PositionalFile, check_records
from peoplepose.io.mcapchunk import ChunkMessage, chunk_messages, chunk_prefix
from peoplepose.io.mcapsummary import read_summary
from peoplepose.io.mcapwriter import (
    FileRecords,
    Seekable,
    StoredChunk,
    message_index_records,
    read_chunk_bytes,
    read_chunk_record,
)
from peoplepose.io.msgs import Encoding, typestore
from peoplepose.io.prefetch import prefetched, read_ahead
from peoplepose.io.raw import Payload, RawMessage

MCAP_MAGIC = b"\x89MCAP0\r\n"
Indexed = TypeVar("Indexed", MetadataIndex, AttachmentIndex)
log = logging.getLogger(__name__)
ROSBAG1_MAGIC = b"#ROSBAG V2.0\n"
# What the reading libraries raise on a corrupt file: their own errors (McapError, rosbags'
# ReaderError), struct / zstd / lz4 / bz2 / sqlite3 failures, and ValueError, KeyError,
# IndexError, AssertionError, OverflowError... from decoding bytes they trusted. Each one means
# "this file is broken" and becomes a RecordingError naming it.
_FOREIGN_ERRORS = (Exception,)


@dataclass(frozen=True)
class Channel:
    """One topic as stored: its type, wire format, schema and the log time of each message."""

    topic: str
    msgtype: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    times: npt.NDArray[np.int64]
    channel_id: int | None = None
    schema_id: int | None = None

    def message(self, log_time_ns: int, publish_time_ns: int, data: Payload) -> RawMessage:
        """One stored message of this channel."""
        return RawMessage(
            self.topic,
            log_time_ns,
            publish_time_ns,
            data,
            self.message_encoding,
            self.schema_name,
            self.schema_encoding,
            self.schema_data,
        )


class Source(Protocol):
    """What every recording format offers."""

    path: Path
    channels: dict[str, Channel]

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages of ``topics`` (all when None) with log time in [start, end), in order."""
        ...

    def close(self) -> None:
        """Release the files."""
        ...


def normalise_type(name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` to ``pkg/msg/Type``."""
    return normalize_msgtype(name) if name.count("/") == 1 else name


def _times(values: Collection[int] | npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    return np.sort(
        np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=np.int64)
    )


def _wrap(path: Path, err: Exception) -> RecordingError:
    if isinstance(err, RecordingError):
        return err
    if isinstance(err, PeopleposeError):
        return RecordingError(path, str(err))
    return RecordingError(path, f"corrupt or truncated recording ({type(err).__name__}: {err})")


def _load_chunk(handle: Seekable, index: ChunkIndex) -> tuple[bytes, bytes, list[ChunkMessage]]:
    """The chunk record ``index`` points at, its message indexes and its messages."""
    record, indexes = read_chunk_bytes(handle, index)
    return record, indexes, chunk_messages(record)


class McapSource:
    """An indexed MCAP file, read by seeking through its chunk and message indexes."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file: IO[bytes] = path.open("rb")
        try:
            self._open()
        except RecordingError:
            self._file.close()
            raise
        except (*_FOREIGN_ERRORS, OSError) as err:
            self._file.close()
            raise _wrap(path, err) from err

    def _open(self) -> None:
        size = self._file.seek(0, 2)
        if size < 2 * len(MCAP_MAGIC) + 9:
            raise RecordingError(self.path, f"truncated MCAP: only {size} bytes")
        self._file.seek(-len(MCAP_MAGIC), 2)
        if self._file.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise RecordingError(
                self.path, "truncated MCAP: the file does not end in the MCAP magic"
            )
        self._size = size
        records = check_records(self._file, self.path, size)
        self._file.seek(0)
        self._bounded = BoundedFile(self._file, size)
        self._reader = SeekingReader(self._bounded)  # type: ignore[arg-type]
        summary = read_summary(self._bounded, size)
        if summary is None:
            raise RecordingError(self.path, "MCAP has no summary section (re-index it)")
        for index in summary.chunk_indexes:
            if index.chunk_start_offset not in records.chunks:
                msg = f"chunk index points at offset {index.chunk_start_offset}, not a chunk"
                raise RecordingError(self.path, msg)
        for cid, channel in summary.channels.items():
            if channel.schema_id and channel.schema_id not in summary.schemas:
                msg = f"channel {cid} names schema {channel.schema_id}, which is missing"
                raise RecordingError(self.path, msg, channel.topic)
        self._summary = summary
        self._file_records = FileRecords(
            self.path,
            tuple(self._indexed(summary.metadata_indexes, records.metadata, "metadata")),
            tuple(self._indexed(summary.attachment_indexes, records.attachments, "attachment")),
        )
        times = self._message_times()
        self.channels = {}
        for cid, channel in summary.channels.items():
            schema = summary.schemas.get(channel.schema_id)
            name = schema.name if schema else ""
            self.channels[channel.topic] = Channel(
                topic=channel.topic,
                msgtype=normalise_type(name) if name else "",
                message_encoding=channel.message_encoding,
                schema_name=name,
                schema_encoding=schema.encoding if schema else "",
                schema_data=bytes(schema.data) if schema else b"",
                times=_times(times.get(cid, [])),
                channel_id=cid,
                schema_id=channel.schema_id,
            )
        self._by_id = {c.channel_id: c for c in self.channels.values()}
        self.copyable_chunks = self._copyable_chunks()
        self._last_chunk: tuple[int, tuple[bytes, bytes, list[ChunkMessage]]] | None = None

    def _message_times(self) -> dict[int, list[int] | npt.NDArray[np.int64]]:
        """Log times per channel id from the message index records, no chunk decompressed."""
        chunks = self._summary.chunk_indexes
        if not chunks or any(not c.message_index_offsets for c in chunks if c.uncompressed_size):
            found: dict[int, list[int]] = {}
            for _, channel, message in self._reader.iter_messages(log_time_order=False):
                found.setdefault(channel.id, []).append(message.log_time)
            return dict(found)
        times: dict[int, list[int]] = {}
        for chunk in chunks:
            if not chunk.message_index_offsets:
                continue
            begin = min(chunk.message_index_offsets.values())
            if begin + chunk.message_index_length > self._size:
                msg = f"message index at {begin} claims {chunk.message_index_length} bytes"
                raise RecordingError(self.path, msg)
            self._bounded.seek(begin)
            block = self._bounded.read(chunk.message_index_length)
            for cid, start, size in message_index_records(block):
                entries = struct.unpack_from(f"<{size // 8}Q", block, start)
                times.setdefault(cid, []).extend(entries[0::2])  # (log time, offset) pairs
        return {cid: np.array(found, np.int64) for cid, found in times.items()}

    def _copyable_chunks(self) -> list[ChunkIndex] | None:
        """The chunk indexes in file order when their chunks can be copied one by one in log-time
        order: no two overlap in time and each topic has one channel. None otherwise."""
        summary = self._summary
        if len(self.channels) != len(summary.channels) or not summary.chunk_indexes:
            return None
        chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
        for before, after in itertools.pairwise(chunks):
            if before.message_end_time > after.message_start_time:
                return None
        return chunks

    def read_chunks(
        self, start_ns: int | None, end_ns: int | None, copy_start: int | None, copy_end: int | None
    ) -> Iterator[tuple[StoredChunk | None, list[RawMessage]]]:
        """Per chunk in file order, its messages in [start, end) in log-time order, with the
        stored chunk itself when it lies wholly in [copy_start, copy_end) (else None).

        The chunks are read and decompressed ``prefetch.read_ahead()`` ahead in a thread. Only
        for files whose ``copyable_chunks`` is not None.
        """
        assert self.copyable_chunks is not None
        wanted = [
            index
            for index in self.copyable_chunks
            if (end_ns is None or index.message_start_time < end_ns)
            and (start_ns is None or index.message_end_time >= start_ns)
        ]
        ahead = read_ahead()
        kept, self._last_chunk = self._last_chunk, None
        fd = os.dup(self._file.fileno())  # the thread's own: closing the source leaves it be

        def load(index: ChunkIndex) -> tuple[bytes, bytes, list[ChunkMessage]]:
            if kept is not None and kept[0] == index.chunk_start_offset:
                return kept[1]
            return _load_chunk(PositionalFile(fd, self._size), index)

        try:
            with contextlib.closing(prefetched(wanted, load, ahead)) as chunks:
                for index, (record, indexes, stored_messages) in chunks:
                    messages, counts = self._chunk_messages(stored_messages, start_ns, end_ns)
                    inside = (copy_start is None or index.message_start_time >= copy_start) and (
                        copy_end is None or index.message_end_time < copy_end
                    )
                    stored = StoredChunk(record, indexes, index, counts) if inside else None
                    yield stored, messages
        except RecordingError:
            raise
        except _FOREIGN_ERRORS as err:
            raise _wrap(self.path, err) from err
        finally:
            os.close(fd)

    def _indexed(
        self, indexes: list[Indexed], found: Mapping[int, int], kind: str
    ) -> Iterator[Indexed]:
        """The summary's ``indexes`` of ``kind`` records that point at such a record of their
        length (``found``: offset -> length); a log warning names each other one."""
        for index in indexes:
            if found.get(index.offset) == index.length:
                yield index
            else:
                log.warning(
                    "%s: %s index %r points at offset %d, not at a %d-byte %s record; "
                    "it is not copied",
                    self.path,
                    kind,
                    index.name,
                    index.offset,
                    index.length,
                    kind,
                )

    def file_records(self) -> FileRecords:
        """The file's metadata and attachment records (their summary indexes, checked at open)."""
        return self._file_records

    def first_messages(self, topics: Collection[str], peek: bool = False) -> dict[str, RawMessage]:
        """The first message (by log time) of each of ``topics`` that has messages, reading
        only the chunks that hold them; with ``peek`` only as far into each as they lie, and
        nothing is kept for a later read. Only for files whose ``copyable_chunks`` is not
        None."""
        assert self.copyable_chunks is not None
        wanted: dict[int, tuple[str, int]] = {}
        for topic in topics:
            channel = self.channels[topic]
            if len(channel.times) and channel.channel_id is not None:
                wanted[channel.channel_id] = (topic, int(channel.times[0]))
        found: dict[str, RawMessage] = {}
        try:
            for index in self.copyable_chunks:
                if not any(
                    topic not in found
                    and index.message_start_time <= time <= index.message_end_time
                    and (not index.message_index_offsets or cid in index.message_index_offsets)
                    for cid, (topic, time) in wanted.items()
                ):
                    continue
                chunk = (
                    self._chunk_prefix(index, wanted, found) if peek else self._read_chunk(index)[2]
                )
                for message in chunk:
                    topic, time = wanted.get(message.channel_id, ("", -1))
                    if message.log_time == time and topic not in found:
                        channel = self._by_id[message.channel_id]
                        found[topic] = channel.message(time, message.publish_time, message.data)
                if len(found) == len(wanted):
                    break
        except _FOREIGN_ERRORS as err:
            raise _wrap(self.path, err) from err
        return found

    def _chunk_prefix(
        self, index: ChunkIndex, wanted: dict[int, tuple[str, int]], found: dict[str, RawMessage]
    ) -> list[ChunkMessage]:
        """The messages of a chunk up to the last of the ``wanted`` (channel id: topic, log time)
        not yet ``found``, decompressing no further."""
        missing = {(cid, time) for cid, (topic, time) in wanted.items() if topic not in found}

        def enough(messages: list[ChunkMessage]) -> bool:
            return missing <= {(m.channel_id, m.log_time) for m in messages}

        return chunk_prefix(read_chunk_record(self._bounded, index), enough)

    def _read_chunk(self, index: ChunkIndex) -> tuple[bytes, bytes, list[ChunkMessage]]:
        """A stored chunk record, its message indexes and its messages; the last chunk read is
        kept, so the first chunk, read at open for the image encodings, is not read twice."""
        last = self._last_chunk
        if last is not None and last[0] == index.chunk_start_offset:
            return last[1]
        found = _load_chunk(self._bounded, index)
        self._last_chunk = (index.chunk_start_offset, found)
        return found

    def _chunk_messages(
        self,
        stored: list[ChunkMessage],
        start_ns: int | None,
        end_ns: int | None,
    ) -> tuple[list[RawMessage], dict[int, int]]:
        """The messages of a chunk (as split) in [start, end) in log-time order, and its
        message count per channel id (all of them, whatever the range)."""
        found: list[RawMessage] = []
        counts: dict[int, int] = {}
        for record in stored:
            channel_id = record.channel_id
            counts[channel_id] = counts.get(channel_id, 0) + 1
            channel = self._by_id.get(channel_id)
            if channel is None:
                msg = f"a chunk holds a message of channel {channel_id}, which is not declared"
                raise RecordingError(self.path, msg)
            if (start_ns is None or record.log_time >= start_ns) and (
                end_ns is None or record.log_time < end_ns
            ):
                found.append(channel.message(record.log_time, record.publish_time, record.data))
        found.sort(key=lambda m: m.log_time_ns)
        return found, counts

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages in log-time order, payloads exactly as stored."""
        wanted = None if topics is None else list(topics)
        info = self.channels
        try:
            for _, channel, message in self._reader.iter_messages(
                topics=wanted, starting_at=start_ns, ending_before=end_ns, log_time_order=True
            ):
                yield info[channel.topic].message(
                    message.log_time, message.publish_time, message.data
                )
        except _FOREIGN_ERRORS as err:
            raise _wrap(self.path, err) from err

    def close(self) -> None:
        """Close the file."""
        self._file.close()


class _BagSource:
    """Shared part of the rosbags-backed sources."""

    path: Path
    channels: dict[str, Channel]
    _reader: Any
    _conns: dict[str, list[Any]]

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages in log-time order, payloads as rosbags returns them."""
        names = self._conns.keys() if topics is None else topics
        conns = [c for t in names for c in self._conns.get(t, [])]
        asked = {c.topic for c in conns}
        if not conns:
            return
        try:
            for conn, timestamp, data in self._reader.messages(conns, start_ns, end_ns):
                if conn.topic not in asked:
                    msg = f"a message of {conn.topic} where the index has one of another topic"
                    raise RecordingError(self.path, f"corrupt bag: {msg}")
                yield self.channels[conn.topic].message(timestamp, timestamp, bytes(data))
        except _FOREIGN_ERRORS as err:
            raise _wrap(self.path, err) from err

    def close(self) -> None:
        """Close the bag."""
        self._reader.close()


class Rosbag1Source(_BagSource):
    """A ROS 1 bag (v2.0), any chunk compression rosbags reads (none, bz2, lz4)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._reader = Rosbag1Reader(path)
        try:
            self._reader.open()
        except _FOREIGN_ERRORS as err:
            raise _wrap(path, err) from err
        self._conns = {}
        for conn in self._reader.connections:
            self._conns.setdefault(conn.topic, []).append(conn)
        self.channels = {}
        for topic, conns in self._conns.items():
            first = conns[0]
            times = [entry.time for c in conns for entry in self._reader.indexes[c.id]]
            self.channels[topic] = Channel(
                topic=topic,
                msgtype=first.msgtype,
                message_encoding=Encoding.ROS1.value,
                schema_name=denormalize_msgtype(first.msgtype),
                schema_encoding="ros1msg",
                schema_data=first.msgdef.data.encode(),
                times=_times(times),
            )


class Rosbag2Source(_BagSource):
    """A ROS 2 bag folder (sqlite3 or mcap storage), read file by file, payloads as stored.

    Each storage file is read on its own (not through rosbags' merged view, whose topic
    matching fails when the QoS in metadata.yaml and in the file differ), so message-level
    zstd payloads stay compressed, as in an MCAP written by rosbag2.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        for file in sorted(path.glob("*.mcap")):
            with file.open("rb") as handle:
                check_records(handle, file, handle.seek(0, 2))
        try:
            self._reader = Rosbag2Reader(path)
            self._reader.open()
        except _FOREIGN_ERRORS as err:
            raise RecordingError(path, f"unsupported ROS 2 bag: {err}") from err
        try:
            self._setup()
        except RecordingError:
            self._reader.close()
            raise
        except _FOREIGN_ERRORS as err:
            self._reader.close()
            raise _wrap(path, err) from err

    def _setup(self) -> None:
        storage = self._reader.storage
        self._storages: list[Any] = list(getattr(storage, "storages", [storage]))
        self._conns = {}
        for conn in [
            *self._reader.connections,
            *(c for s in self._storages for c in s.connections),
        ]:
            fmt = conn.ext.serialization_format
            if fmt != Encoding.CDR.value:
                msg = f"unknown message encoding {fmt!r} (expected 'cdr')"
                raise RecordingError(self.path, msg, conn.topic)
            self._conns.setdefault(conn.topic, []).append(conn)
        found: dict[str, list[int]] = {t: [] for t in self._conns}
        for raw in self.read(None, None, None):
            found[raw.topic].append(raw.log_time_ns)
        self.channels = {
            topic: Channel(
                topic=topic,
                msgtype=conns[0].msgtype,
                message_encoding=Encoding.CDR.value,
                schema_name=conns[0].msgtype,
                schema_encoding="ros2msg",
                schema_data=_ros2_msgdef(conns),
                times=_times(found[topic]),
            )
            for topic, conns in self._conns.items()
        }

    def _storage_messages(
        self, storage: Any, topics: Collection[str] | None, start: int | None, end: int | None
    ) -> Iterator[tuple[int, str, bytes]]:
        conns = [c for c in storage.connections if topics is None or c.topic in topics]
        if conns:
            for conn, timestamp, data in storage.messages(conns, start, end):
                yield timestamp, conn.topic, bytes(data)

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages in log-time order across the bag's files, payloads as stored."""
        wanted = None if topics is None else set(topics)
        streams = [self._storage_messages(s, wanted, start_ns, end_ns) for s in self._storages]
        channels = getattr(self, "channels", None)
        try:
            for timestamp, topic, data in heapq.merge(*streams, key=lambda item: item[0]):
                if channels is None:
                    yield RawMessage(topic, timestamp, timestamp, data, "cdr", "", "", b"")
                    continue
                yield channels[topic].message(timestamp, timestamp, data)
        except _FOREIGN_ERRORS as err:
            raise _wrap(self.path, err) from err


def _ros2_msgdef(conns: list[Any]) -> bytes:
    """The definition stored in the bag, else the default typestore's."""
    for conn in conns:
        if conn.msgdef.data:
            return str(conn.msgdef.data).encode()
    store = typestore(Encoding.CDR)
    if conns[0].msgtype in store.types:
        return store.generate_msgdef(conns[0].msgtype, ros_version=2)[0].encode()
    return b""


FORMATS: Mapping[str, Callable[[Path], Source]] = {
    "mcap": McapSource,
    "rosbag1": Rosbag1Source,
    "rosbag2": Rosbag2Source,
}


def sniff(path: Path) -> str:
    """The format of a recording from its own bytes: 'mcap', 'rosbag1' or 'rosbag2'."""
    if path.is_dir():
        if (path / "metadata.yaml").is_file():
            return "rosbag2"
        raise RecordingError(path, "folder is no ROS 2 bag (no metadata.yaml)")
    with path.open("rb") as handle:
        head = handle.read(16)
    if head.startswith(MCAP_MAGIC):
        return "mcap"
    if head.startswith(ROSBAG1_MAGIC):
        return "rosbag1"
    if not head:
        raise RecordingError(path, "empty file, not a recording")
    raise RecordingError(path, "not a recording (neither MCAP nor ROS 1 bag v2.0)")


def open_source(path: Path) -> Source:
    """Open a recording of any supported format."""
    if not path.exists():
        raise FileNotFoundError(2, "no such file or directory", str(path))
    try:
        return FORMATS[sniff(path)](path)
    except OSError as err:
        raise RecordingError(path, f"cannot read: {err.strerror or err}") from err
