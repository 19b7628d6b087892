"""What the rosbags-backed sources share: reading messages through connections, and the
errors rosbags and the libraries under it raise on a broken bag."""

from __future__ import annotations

import sqlite3
import struct
from collections.abc import Callable, Collection, Iterable, Iterator
from pathlib import Path
from typing import Any

import apsw
from rosbags.rosbag1 import ReaderError as Rosbag1ReaderError
from rosbags.rosbag2 import ReaderError as Rosbag2ReaderError

from peoplepose.errors import RecordingError
from peoplepose.io.formats.source import StoredBatch, Window, first_by_reading, one_by_one
from peoplepose.io.mcap.chunks import FileRecords
from peoplepose.io.stored import Channel, RawMessage

BROKEN_BAG = (
    Rosbag1ReaderError,
    Rosbag2ReaderError,
    sqlite3.DatabaseError,
    apsw.Error,  # rosbags reads ROS 2 sqlite3 storage through apsw
    struct.error,
    EOFError,
    UnicodeDecodeError,
    OSError,  # bz2's "Invalid data stream" on a corrupt ROS 1 chunk
    RuntimeError,  # lz4.frame's "LZ4F_decompress failed" on a corrupt chunk
    KeyError,  # rosbags.rosbag1 looking up a message's connection id
    AssertionError,  # rosbags.rosbag1 asserting a message's index time is its header's
    ValueError,  # rosbags.rosbag1 taking an unknown opcode for its RecordType enum
    MemoryError,  # rosbags' ROS 2 mcap storage reading what a lying length claims,
    OverflowError,  # or a length past the index size
)
"""What reading a bag's bytes raises when they are broken: rosbags' reader errors, sqlite3's,
struct, end-of-data and text failures from its record parsers, the errors of the bz2 and lz4
decompressors it calls, and the lookups and asserts rosbags.rosbag1 makes on the data (the
fuzz suite found each one; tests/regressions keeps inputs)."""


def type_channels(
    conns: Iterable[Any], make: Callable[[str, str, list[Any], int], Channel]
) -> dict[tuple[str, str], Channel]:
    """One channel per (topic, message type) of a bag's connections, numbered from 1 in the
    order they first appear, made by ``make(topic, msgtype, its connections, id)``."""
    groups: dict[tuple[str, str], list[Any]] = {}
    for conn in conns:
        groups.setdefault((conn.topic, conn.msgtype), []).append(conn)
    return {
        key: make(key[0], key[1], found, number)
        for number, (key, found) in enumerate(groups.items(), 1)
    }


def broken(path: Path, err: Exception) -> RecordingError:
    """The RecordingError for a foreign error raised while reading the bag at ``path``."""
    return RecordingError(path, f"corrupt or truncated recording ({type(err).__name__}: {err})")


class BagSource:
    """The shared part of the rosbags-backed sources (``Source``): messages through rosbags'
    connections, one a batch, no chunks to copy and no file records."""

    path: Path
    channels: dict[str, Channel]
    stored_channels: list[Channel]
    _reader: Any
    _conns: dict[str, list[Any]]
    _channel_of: dict[tuple[str, str], Channel]
    copies_chunks = False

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
                channel = self._channel_of[conn.topic, conn.msgtype]
                yield channel.message(timestamp, timestamp, bytes(data))
        except BROKEN_BAG as err:
            raise broken(self.path, err) from err

    def batches(
        self, topics: Collection[str] | None, window: Window, copy: Window
    ) -> Iterator[StoredBatch]:
        """The messages of ``window``, one a batch (a bag has no chunks to copy)."""
        return one_by_one(self, topics, window)

    def first_messages(self, topics: Collection[str], peek: bool = False) -> dict[str, RawMessage]:
        """The first message of each of ``topics``, by reading from the earliest on."""
        return first_by_reading(self, topics)

    def file_records(self) -> FileRecords:
        """None: a bag has no MCAP metadata or attachment records."""
        return FileRecords()

    def close(self) -> None:
        """Close the bag."""
        self._reader.close()
