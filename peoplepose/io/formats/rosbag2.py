"""A ROS 2 bag folder (sqlite3 or mcap storage), read through rosbags file by file."""

from __future__ import annotations

import heapq
import struct
from collections.abc import Collection, Iterator
from pathlib import Path
from typing import Any

import yaml
from mcap.exceptions import McapError
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.rosbag2.storage_mcap import McapReader as StorageMcapReader

from peoplepose.errors import RecordingError
from peoplepose.io.formats.bag import BROKEN_BAG, BagSource, broken, type_channels
from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.formats.source import by_topic, sorted_times
from peoplepose.io.mcap.guard import check_records
from peoplepose.io.mcap.summary import read_summary
from peoplepose.io.messages.definitions import Encoding, typestore
from peoplepose.io.stored import Channel, RawMessage


class Rosbag2Source(BagSource):
    """A ROS 2 bag folder (sqlite3 or mcap storage), read file by file, payloads as stored.

    Each storage file is read on its own (not through rosbags' merged view, whose topic
    matching fails when the QoS in metadata.yaml and in the file differ), so message-level
    zstd payloads stay compressed, as in an MCAP written by rosbag2. MCAP storage files are
    read by ``McapSource``, so that their channel metadata and sequence numbers are kept.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        for file in sorted(path.glob("*.mcap")):
            _check_storage(file)
        try:
            self._reader = Rosbag2Reader(path)
            self._reader.open()
        except BROKEN_BAG as err:
            raise _unsupported(path, err) from err
        self._files: list[McapSource] = []
        try:
            self._setup()
        except RecordingError:
            self.close()
            raise
        except BROKEN_BAG as err:
            self.close()
            raise broken(path, err) from err

    def close(self) -> None:
        """Close the bag and its MCAP storage files."""
        for file in self._files:
            file.close()
        self._reader.close()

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
        if all(isinstance(s, StorageMcapReader) for s in self._storages):
            for storage in self._storages:
                self._files.append(McapSource(Path(storage.path)))
            self.stored_channels = [c for file in self._files for c in file.stored_channels]
            self.channels = by_topic(self.stored_channels)
            return
        found: dict[tuple[str, str], list[int]] = {}
        for raw in self.read(None, None, None):
            found.setdefault((raw.topic, raw.schema_name), []).append(raw.log_time_ns)
        conns = [c for topic_conns in self._conns.values() for c in topic_conns]

        def channel(topic: str, msgtype: str, same: list[Any], number: int) -> Channel:
            return Channel(
                topic=topic,
                msgtype=msgtype,
                message_encoding=Encoding.CDR.value,
                schema_name=msgtype,
                schema_encoding="ros2msg",
                schema_data=_ros2_msgdef(same),
                times=sorted_times(found.get((topic, msgtype), [])),
                channel_id=number,
            )

        self._channel_of = type_channels(conns, channel)
        self.stored_channels = list(self._channel_of.values())
        self.channels = by_topic(self.stored_channels)

    def _storage_messages(
        self, storage: Any, topics: Collection[str] | None, start: int | None, end: int | None
    ) -> Iterator[tuple[int, tuple[str, str], bytes]]:
        conns = [c for c in storage.connections if topics is None or c.topic in topics]
        if conns:
            for conn, timestamp, data in storage.messages(conns, start, end):
                yield timestamp, (conn.topic, conn.msgtype), bytes(data)

    def read(
        self, topics: Collection[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[RawMessage]:
        """Messages in log-time order across the bag's files, payloads as stored."""
        wanted = None if topics is None else set(topics)
        if self._files:
            yield from heapq.merge(
                *(f.read(_present(f, wanted), start_ns, end_ns) for f in self._files),
                key=lambda raw: raw.log_time_ns,
            )
            return
        streams = [self._storage_messages(s, wanted, start_ns, end_ns) for s in self._storages]
        channels = getattr(self, "_channel_of", None)
        try:
            for timestamp, key, data in heapq.merge(*streams, key=lambda item: item[0]):
                if channels is None:  # while the channels are being found: their types
                    yield RawMessage(key[0], timestamp, timestamp, data, "cdr", key[1], "", b"")
                    continue
                yield channels[key].message(timestamp, timestamp, data)
        except BROKEN_BAG as err:
            raise broken(self.path, err) from err


def _unsupported(path: Path, err: Exception) -> RecordingError:
    """The error for a bag folder rosbags cannot open; a metadata.yaml that does not parse is
    named with what is wrong and where (rosbags quotes the parser's lines, carets and all)."""
    metadata = path / "metadata.yaml"
    try:
        yaml.safe_load(metadata.read_text(encoding="utf-8", errors="replace"))
    except OSError:
        pass
    except yaml.YAMLError as bad:
        mark = getattr(bad, "problem_mark", None)
        where = "" if mark is None else f" at line {mark.line + 1}, column {mark.column + 1}"
        problem = getattr(bad, "problem", None) or "not YAML"
        return RecordingError(metadata, f"not valid YAML: {problem}{where}")
    return RecordingError(path, f"unsupported ROS 2 bag: {err}")


def _present(file: McapSource, topics: set[str] | None) -> set[str] | None:
    """Those of ``topics`` that a storage file holds (all: None)."""
    return None if topics is None else topics & file.channels.keys()


def _check_storage(file: Path) -> None:
    """Refuse an MCAP storage file whose records or summary lie, before rosbags reads it (it
    reads whatever a length claims)."""
    with file.open("rb") as handle:
        size = handle.seek(0, 2)
        check_records(handle, file, size)
        try:
            read_summary(handle, size)
        except (ValueError, struct.error, McapError) as err:
            reason = str(err) or "a record shorter than its fields"
            raise RecordingError(file, f"corrupt MCAP summary ({reason})") from err


def _ros2_msgdef(conns: list[Any]) -> bytes:
    """The definition stored in the bag, else the default typestore's."""
    for conn in conns:
        if conn.msgdef.data:
            return str(conn.msgdef.data).encode()
    store = typestore(Encoding.CDR)
    if conns[0].msgtype in store.types:
        return store.generate_msgdef(conns[0].msgtype, ros_version=2)[0].encode()
    return b""
