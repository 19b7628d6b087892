"""An MCAP file, read by seeking through its summary, chunk and message indexes.

The summary is read once (``mcap.summary.read_summary``); where it does not index everything
(``mcap.scan.summary_complete``: no summary, no repeated channels or schemas, chunks or message
indexes missing, messages outside chunks) one scan of the data section rebuilds it
(``mcap.scan.scan_summary``). Chunks are read with their message
indexes and split by ``mcap.chunks``, in log-time order whether or not they overlap. Chunks
that do not overlap in time are handed out whole (``batches``) so a copy can take them as they
are stored, and are read ahead in a thread (``readahead``).
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import struct
from collections.abc import Collection, Iterator, Mapping
from pathlib import Path
from typing import IO, TypeVar

import numpy as np
import numpy.typing as npt
import zstandard
from mcap.exceptions import EndOfFile, McapError
from mcap.records import AttachmentIndex, ChunkIndex, MetadataIndex, Schema
from mcap.records import Channel as McapChannel
from mcap.summary import Summary

from peoplepose.errors import ChunkFormatError, RecordingError
from peoplepose.io.formats.source import (
    StoredBatch,
    Window,
    by_topic,
    first_by_reading,
    normalise_type,
    sorted_times,
)
from peoplepose.io.mcap.chunks import (
    ChunkMessage,
    FileRecords,
    LoadedChunk,
    StoredChunk,
    chunk_at,
    chunk_prefix,
    load_chunk,
    message_index_records,
    read_chunk_record,
)
from peoplepose.io.mcap.guard import BoundedFile, PositionalFile, TopLevelRecords, check_records
from peoplepose.io.mcap.ordered import in_log_time_order
from peoplepose.io.mcap.records import MAGIC, RECORD_HEAD, message_index_times
from peoplepose.io.mcap.scan import ScannedSummary, add_unindexed, scan_summary, summary_complete
from peoplepose.io.mcap.summary import read_summary
from peoplepose.io.readahead import prefetched, read_ahead
from peoplepose.io.stored import Channel, RawMessage

Indexed = TypeVar("Indexed", MetadataIndex, AttachmentIndex)
log = logging.getLogger(__name__)
BROKEN_MCAP = (
    McapError,
    ChunkFormatError,
    EOFError,
    struct.error,
    zstandard.ZstdError,
    UnicodeDecodeError,
    ValueError,
    OverflowError,  # a uint64 time or offset past what numpy's int64 or a seek takes
)
"""What reading an MCAP's bytes raises when they are broken: the mcap library's errors, the
chunk parser's (lz4 failures included), a read past the end, struct and zstd failures, bad
text, the summary reader's ValueError, and numbers too large for their use."""


def _broken(path: Path, err: Exception) -> RecordingError:
    return RecordingError(path, f"corrupt or truncated recording ({type(err).__name__}: {err})")


def stored_channel(
    channel: McapChannel, schema: Schema | None, times: Collection[int] | npt.NDArray[np.int64]
) -> Channel:
    """One channel record (and its schema record) as a ``Channel``."""
    name = schema.name if schema else ""
    return Channel(
        topic=channel.topic,
        msgtype=normalise_type(name) if name else "",
        message_encoding=channel.message_encoding,
        schema_name=name,
        schema_encoding=schema.encoding if schema else "",
        schema_data=bytes(schema.data) if schema else b"",
        times=sorted_times(times),
        channel_id=channel.id,
        schema_id=channel.schema_id,
        metadata=dict(channel.metadata),
    )


class McapSource:
    """An MCAP file (``Source``): chunks and messages by seeking, through its own summary or
    one rebuilt by a scan."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file: IO[bytes] = path.open("rb")
        try:
            self._open()
        except BROKEN_MCAP as err:
            self._file.close()
            raise _broken(path, err) from err
        except BaseException:
            self._file.close()
            raise

    def _open(self) -> None:
        size = self._file.seek(0, 2)
        if size < 2 * len(MAGIC) + RECORD_HEAD.size:
            raise RecordingError(self.path, f"truncated MCAP: only {size} bytes")
        self._file.seek(-len(MAGIC), 2)
        if self._file.read(len(MAGIC)) != MAGIC:
            raise RecordingError(
                self.path, "truncated MCAP: the file does not end in the MCAP magic"
            )
        self._size = size
        records = check_records(self._file, self.path, size)
        self._file.seek(0)
        self._bounded = BoundedFile(self._file, size)
        summary, scanned = self._summary_of(records)
        for index in summary.chunk_indexes:
            if index.chunk_start_offset not in records.chunks:
                msg = f"chunk index points at offset {index.chunk_start_offset}, not a chunk"
                raise RecordingError(self.path, msg)
        for cid, channel in summary.channels.items():
            if channel.schema_id and channel.schema_id not in summary.schemas:
                msg = f"channel {cid} names schema {channel.schema_id}, which is missing"
                raise RecordingError(self.path, msg, channel.topic)
        self._summary = summary
        self.indexed = scanned is None
        """Whether the file is read through its own summary section (else through a scan)."""
        self._file_records = FileRecords(
            self.path,
            tuple(self._indexed(summary.metadata_indexes, records.metadata, "metadata")),
            tuple(self._indexed(summary.attachment_indexes, records.attachments, "attachment")),
        )
        times = self._message_times() if scanned is None else scanned.times
        self.stored_channels = [
            stored_channel(channel, summary.schemas.get(channel.schema_id), times.get(cid, []))
            for cid, channel in sorted(summary.channels.items())
        ]
        self.channels = by_topic(self.stored_channels)
        self._by_id = {c.channel_id: c for c in self.stored_channels if c.channel_id is not None}
        self._copyable = None if scanned is not None else self._copyable_chunks()
        self._last_chunk: tuple[int, LoadedChunk] | None = None

    def _summary_of(self, records: TopLevelRecords) -> tuple[Summary, ScannedSummary | None]:
        """The file's summary section where it indexes everything (``scan.summary_complete``),
        its unindexed metadata and attachment records added; else a summary rebuilt by a scan
        of the data section (``scan.scan_summary``), given as the second item too."""
        try:
            summary = read_summary(self._bounded, self._size)
        except (struct.error, EndOfFile) as err:  # a record too short for its fields: scan
            log.warning("%s: malformed summary record (%s); scanning the data", self.path, err)
            summary = None
        if summary is not None and summary_complete(summary, records):
            add_unindexed(self._bounded, summary, records)
            return summary, None
        scanned = scan_summary(self._bounded, self._size)
        if scanned.loose:
            scanned.summary.chunk_indexes.clear()  # only a scan reads loose messages in order
        return scanned.summary, scanned

    def _message_times(self) -> dict[int, list[int] | npt.NDArray[np.int64]]:
        """Log times per channel id from the message index records, no chunk decompressed."""
        chunks = self._summary.chunk_indexes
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
                times.setdefault(cid, []).extend(message_index_times(block, start, size))
        return {cid: np.array(found, np.int64) for cid, found in times.items()}

    def _copyable_chunks(self) -> list[ChunkIndex] | None:
        """The chunk indexes in file order when their chunks can be copied one by one in log-time
        order: no two overlap in time and each topic has one channel. None otherwise."""
        summary = self._summary
        if len(self.channels) != len(self.stored_channels) or not summary.chunk_indexes:
            return None
        chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
        for before, after in itertools.pairwise(chunks):
            if before.message_end_time > after.message_start_time:
                return None
        return chunks

    @property
    def copies_chunks(self) -> bool:
        """Whether ``batches`` hands out whole stored chunks (they do not overlap in time)."""
        return self._copyable is not None

    def batches(
        self, topics: Collection[str] | None, window: Window, copy: Window
    ) -> Iterator[StoredBatch]:
        """Per chunk in log-time order, its messages in ``window`` in log-time order, with the
        stored chunk itself when it lies wholly in ``copy`` (only where ``copies_chunks``;
        else one message a batch). ``topics`` only narrows what a chunk-less read reads."""
        if self._copyable is None:
            for raw in self.read(topics, *window):
                yield StoredBatch(None, [raw])
            return
        yield from self._chunk_batches(self._copyable, window, copy)

    def _chunk_batches(
        self, chunks: list[ChunkIndex], window: Window, copy: Window
    ) -> Iterator[StoredBatch]:
        """The chunks are read and decompressed ``readahead.read_ahead()`` ahead in a thread."""
        start_ns, end_ns = window
        wanted = [
            index
            for index in chunks
            if (end_ns is None or index.message_start_time < end_ns)
            and (start_ns is None or index.message_end_time >= start_ns)
        ]
        ahead = read_ahead()
        kept, self._last_chunk = self._last_chunk, None
        fd = os.dup(self._file.fileno())  # the thread's own: closing the source leaves it be

        def load(index: ChunkIndex) -> LoadedChunk:
            if kept is not None and kept[0] == index.chunk_start_offset:
                return kept[1]
            return load_chunk(PositionalFile(fd, self._size), index)

        try:
            with contextlib.closing(prefetched(wanted, load, ahead)) as loaded:
                for index, (record, indexes, stored_messages) in loaded:
                    messages, counts = self._chunk_messages(stored_messages, start_ns, end_ns)
                    inside = (copy[0] is None or index.message_start_time >= copy[0]) and (
                        copy[1] is None or index.message_end_time < copy[1]
                    )
                    stored = StoredChunk(record, indexes, index, counts) if inside else None
                    yield StoredBatch(stored, messages)
        except BROKEN_MCAP as err:
            raise _broken(self.path, err) from err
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
        nothing is kept for a later read."""
        if self._copyable is None:
            return first_by_reading(self, topics)
        wanted: dict[int, tuple[str, int]] = {}
        for topic in topics:
            channel = self.channels[topic]
            if len(channel.times) and channel.channel_id is not None:
                wanted[channel.channel_id] = (topic, int(channel.times[0]))
        found: dict[str, RawMessage] = {}
        try:
            for index in self._copyable:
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
                        found[topic] = channel.message(
                            time, message.publish_time, message.data, message.sequence
                        )
                if len(found) == len(wanted):
                    break
        except BROKEN_MCAP as err:
            raise _broken(self.path, err) from err
        return found

    def _chunk_prefix(
        self, index: ChunkIndex, wanted: dict[int, tuple[str, int]], found: dict[str, RawMessage]
    ) -> list[ChunkMessage]:
        """The messages of a chunk up to the last of the ``wanted`` (channel id: topic, log time)
        not yet ``found``, decompressing no further."""
        missing = {(cid, time) for cid, (topic, time) in wanted.items() if topic not in found}

        def enough(messages: list[ChunkMessage]) -> bool:
            return missing <= {(m.channel_id, m.log_time) for m in messages}

        with chunk_at(index.chunk_start_offset):
            return chunk_prefix(read_chunk_record(self._bounded, index), enough)

    def _read_chunk(self, index: ChunkIndex) -> LoadedChunk:
        """A stored chunk record, its message indexes and its messages; the last chunk read is
        kept, so the first chunk, read at open for the image encodings, is not read twice."""
        last = self._last_chunk
        if last is not None and last[0] == index.chunk_start_offset:
            return last[1]
        found = load_chunk(self._bounded, index)
        self._last_chunk = (index.chunk_start_offset, found)
        return found

    def _channel(self, channel_id: int) -> Channel:
        channel = self._by_id.get(channel_id)
        if channel is None:
            msg = f"a chunk holds a message of channel {channel_id}, which is not declared"
            raise RecordingError(self.path, msg)
        return channel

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
            channel = self._channel(channel_id)
            if (start_ns is None or record.log_time >= start_ns) and (
                end_ns is None or record.log_time < end_ns
            ):
                found.append(
                    channel.message(
                        record.log_time, record.publish_time, record.data, record.sequence
                    )
                )
        found.sort(key=lambda m: m.log_time_ns)
        return found, counts

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages in log-time order (ties in file order), payloads exactly as stored."""
        ids = None if topics is None else {self.channels[t].channel_id for t in topics}
        try:
            chunks = self._summary.chunk_indexes
            for message in in_log_time_order(self._bounded, chunks, ids, start_ns, end_ns):
                channel = self._channel(message.channel_id)
                yield channel.message(
                    message.log_time, message.publish_time, message.data, message.sequence
                )
        except BROKEN_MCAP as err:
            raise _broken(self.path, err) from err

    def close(self) -> None:
        """Close the file."""
        self._file.close()
