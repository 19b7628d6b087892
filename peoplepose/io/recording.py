"""Open any recording, find its RGB-D streams, and stream synchronised Frames from it.

One frame per depth message. The rgb, labels, CameraInfo and ground-truth messages are
paired to it by nearest header stamp within the sync tolerance, chosen among the messages
logged within a fixed margin of the depth message, so a time slice read with that margin
pairs exactly as a full read does.
"""

from __future__ import annotations

import functools
import logging
import struct
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import zstandard
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from peoplepose.errors import DecodeError, RecordingError, StreamError
from peoplepose.frame import CameraModel, Frame
from peoplepose.io.discovery import CAMERA_INFO, COMPRESSED, IMAGE, choose_roles
from peoplepose.io.fastimage import IMAGE_LAYOUT_TYPES, parse_image
from peoplepose.io.fastpeople import PEOPLE_LAYOUT_TYPES, parse_pose_list
from peoplepose.io.images import decode_image
from peoplepose.io.mcapwriter import FileRecords, StoredChunk
from peoplepose.io.msgs import PEOPLE_POSE_LIST, Encoding, pose_list_from_msg, typestore
from peoplepose.io.raw import Payload, RawMessage, StreamInfo
from peoplepose.io.sources import Channel, McapSource, Source, open_source
from peoplepose.people import PeoplePoseList

__all__ = ["RawMessage", "Recording", "StreamInfo", "open_recording"]

log = logging.getLogger(__name__)

ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"
SYNC_MARGIN_NS = 250_000_000
DEFAULT_TOLERANCE_NS = 50_000_000
MAX_MESSAGE_BYTES = 512 * 2**20
_SECONDARY = ("rgb", "labels", "info", "ground_truth")


def _unpack(data: Payload, path: Path, topic: str) -> Payload:
    """Undo rosbag2's message-level zstd compression, when the payload has it."""
    if data[:4] != ZSTD_MAGIC:
        return data
    try:
        declared = zstandard.get_frame_parameters(data).content_size
        if declared != zstandard.CONTENTSIZE_UNKNOWN and declared > MAX_MESSAGE_BYTES:
            msg = f"zstd payload claims {declared} bytes, over the 512 MiB limit"
            raise DecodeError(path, msg, topic)
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=MAX_MESSAGE_BYTES)
    except zstandard.ZstdError as err:
        raise DecodeError(path, f"zstd payload cannot be decompressed: {err}", topic) from err


_STAMP_LITTLE, _STAMP_BIG = struct.Struct("<iI"), struct.Struct(">iI")


def _header_stamp(data: Payload, encoding: Encoding, path: Path, topic: str) -> int:
    """The header stamp of a message whose first field is std_msgs/Header, without decoding."""
    if len(data) < 12:
        raise DecodeError(path, f"message of {len(data)} bytes is too short for a header", topic)
    stamp = _STAMP_BIG if encoding is Encoding.CDR and data[1] == 0 else _STAMP_LITTLE
    sec, nsec = stamp.unpack_from(data, 4)
    return int(sec) * 1_000_000_000 + int(nsec)


@dataclass(slots=True)
class _Candidate:
    stamp: int
    log_time: int
    data: Payload


@dataclass(slots=True)
class _Pending:
    candidate: _Candidate
    index: int
    best: dict[str, tuple[int, _Candidate]] = field(default_factory=dict)

    def offer(self, role: str, other: _Candidate, tolerance: int) -> None:
        gap = abs(other.stamp - self.candidate.stamp)
        if gap > tolerance:
            return
        current = self.best.get(role)
        if current is None or gap < current[0]:
            self.best[role] = (gap, other)


def _file_typestore(channels: list[Channel], encoding: Encoding) -> Typestore | None:
    """A typestore with the types of these channels registered from their embedded schemas."""
    schemas = tuple(
        sorted(
            {
                (c.msgtype, c.schema_data)
                for c in channels
                if c.schema_data and c.schema_encoding in ("ros1msg", "ros2msg")
            }
        )
    )
    return _schema_typestore(schemas, encoding)


@functools.lru_cache(maxsize=64)
def _schema_typestore(
    schemas: tuple[tuple[str, bytes], ...], encoding: Encoding
) -> Typestore | None:
    """The typestore for one set of embedded schemas; built once per process (it is costly)."""
    store = get_typestore(Stores.ROS1_NOETIC if encoding is Encoding.ROS1 else Stores.ROS2_HUMBLE)
    try:
        for msgtype, schema_data in schemas:
            store.register(get_types_from_msg(schema_data.decode(), msgtype))
    except Exception:
        return None
    return store


def _defines_as_ours(store: Typestore, encoding: Encoding, names: tuple[str, ...]) -> bool:
    """Whether ``store`` defines every type of ``names`` as this package's typestore does."""
    ours = typestore(encoding).fielddefs
    return all(store.fielddefs.get(n) == ours[n] for n in names)


class Recording:
    """An open recording: its streams, the role chosen for each, Frames and raw messages."""

    def __init__(
        self,
        source: Source,
        overrides: dict[str, str | None],
        sync_tolerance_ns: int | None = None,
        peek: bool = False,
    ) -> None:
        self.path = source.path
        self._source = source
        channels = source.channels
        if not any(len(c.times) for c in channels.values()):
            raise RecordingError(self.path, "empty recording: it holds no messages")
        self.encoding = self._encoding(channels)
        self._decoders: dict[str, Callable[[Payload], Any]] = {}
        self._store = _file_typestore(
            [c for c in channels.values() if c.msgtype in (IMAGE, COMPRESSED, CAMERA_INFO)],
            self.encoding,
        )
        image_encodings = self._first_encodings(channels, peek)
        table = {t: (c.msgtype, image_encodings[t], len(c.times)) for t, c in channels.items()}
        chosen = choose_roles(self.path, table, overrides)
        role_of = {topic: role for role, topic in chosen.items()}
        self.streams = [
            StreamInfo(
                topic=t,
                msgtype=c.msgtype,
                role=role_of.get(t),
                encoding=image_encodings[t],
                count=len(c.times),
                first_ns=int(c.times[0]) if len(c.times) else 0,
                last_ns=int(c.times[-1]) if len(c.times) else 0,
            )
            for t, c in sorted(channels.items())
        ]
        by_topic = {s.topic: s for s in self.streams}
        self.roles: dict[str, StreamInfo] = {role: by_topic[t] for role, t in chosen.items()}
        self.tolerance_ns = (
            sync_tolerance_ns if sync_tolerance_ns is not None else self._tolerance()
        )
        self._first_camera: CameraModel | None = None
        self._last_camera: tuple[tuple[bytes, bytes, tuple[int, ...]], CameraModel] | None = None
        if "depth" in self.roles and "info" not in self.roles:
            log.warning("%s: no CameraInfo stream, using the Kinect defaults", self.path)

    def _encoding(self, channels: dict[str, Channel]) -> Encoding:
        found = {c.message_encoding for c in channels.values() if len(c.times)}
        for enc in (Encoding.CDR, Encoding.ROS1):
            if enc.value in found:
                return enc
        raise RecordingError(self.path, f"unknown message encoding {sorted(found)[0]!r}")

    def _decoder(self, topic: str) -> Callable[[Payload], Any]:
        if topic not in self._decoders:
            channel = self._source.channels[topic]
            store = self._store
            if store is None or channel.msgtype not in store.types:
                store = typestore(self.encoding)
            if channel.msgtype not in store.types:
                msg = f"no definition for message type {channel.msgtype!r}"
                raise DecodeError(self.path, msg, topic)
            if self.encoding is Encoding.ROS1:
                decode = store.deserialize_ros1
            else:
                decode = store.deserialize_cdr
            msgtype = channel.msgtype
            if msgtype == IMAGE and _defines_as_ours(store, self.encoding, IMAGE_LAYOUT_TYPES):
                self._decoders[topic] = lambda data: (
                    parse_image(data, self.encoding) or decode(bytes(data), msgtype)
                )
            else:
                self._decoders[topic] = lambda data: decode(bytes(data), msgtype)
        return self._decoders[topic]

    def decode(self, topic: str, data: Payload) -> Any:
        """Deserialise one stored payload of ``topic`` (message-level zstd undone)."""
        payload = _unpack(data, self.path, topic)
        try:
            return self._decoder(topic)(payload)
        except (DecodeError, RecordingError):
            raise
        except Exception as err:
            msg = f"message cannot be decoded ({type(err).__name__}: {err})"
            raise DecodeError(self.path, msg, topic) from err

    def _first_encodings(self, channels: dict[str, Channel], peek: bool) -> dict[str, str | None]:
        """The encoding (or format) of the first message of each image topic (``peek``: see
        ``open_recording``)."""
        images = [
            t
            for t, c in channels.items()
            if c.msgtype in (IMAGE, COMPRESSED)
            and c.message_encoding in (Encoding.CDR.value, Encoding.ROS1.value)
            and len(c.times)
        ]
        found: dict[str, str | None] = dict.fromkeys(channels)
        for topic, raw in self._first_messages(images, peek).items():
            message = self.decode(topic, raw.data)
            compressed = channels[topic].msgtype == COMPRESSED
            found[topic] = str(message.format if compressed else message.encoding)
        return found

    def _first_messages(self, topics: list[str], peek: bool) -> dict[str, RawMessage]:
        """The first message of each topic: from the chunks that hold them in an indexed MCAP,
        else in one read from the earliest (topics whose first messages lie together, as
        they usually do, cost one pass)."""
        source = self._source
        if isinstance(source, McapSource) and source.copyable_chunks is not None:
            return source.first_messages(topics, peek)
        channels = source.channels
        first = {t: int(channels[t].times[0]) for t in topics}
        found: dict[str, RawMessage] = {}
        for topic in sorted(topics, key=lambda t: (first[t], t)):
            if topic in found:
                continue
            wanted = [t for t in topics if t not in found and first[t] >= first[topic]]
            for raw in source.read(wanted, first[topic], None):
                if raw.topic not in found and raw.log_time_ns == first[raw.topic]:
                    found[raw.topic] = raw
                if topic in found:
                    break
        return found

    def _tolerance(self) -> int:
        depth = self.roles.get("depth")
        if depth is None:
            return DEFAULT_TOLERANCE_NS
        times = self._source.channels[depth.topic].times
        if len(times) < 2:
            return DEFAULT_TOLERANCE_NS
        return max(1, int(np.median(np.diff(times)) // 2))

    def stored_channels(self) -> list[Channel]:
        """Every stored topic with its wire format and schema, sorted by topic."""
        return [self._source.channels[topic] for topic in sorted(self._source.channels)]

    def time_range(self) -> tuple[int, int]:
        """First and last log time of the recording, ns."""
        used = [s for s in self.streams if s.count]
        return min(s.first_ns for s in used), max(s.last_ns for s in used)

    def messages(
        self, start_ns: int | None = None, end_ns: int | None = None
    ) -> Iterator[RawMessage]:
        """Every message with log time in [start_ns, end_ns), in log-time order, as stored."""
        return self._source.read(None, start_ns, end_ns)

    @property
    def copies_chunks(self) -> bool:
        """Whether ``frames`` can hand whole stored chunks to a ``chunk_tap``."""
        source = self._source
        return isinstance(source, McapSource) and source.copyable_chunks is not None

    def file_records(self) -> FileRecords:
        """An MCAP input's metadata and attachment records (none from a bag)."""
        source = self._source
        return source.file_records() if isinstance(source, McapSource) else FileRecords()

    def frames(
        self,
        start_ns: int | None = None,
        end_ns: int | None = None,
        tap: Callable[[RawMessage], None] | None = None,
        chunk_tap: Callable[[StoredChunk], None] | None = None,
    ) -> Iterator[Frame]:
        """Synchronised Frames whose depth message log time is in [start_ns, end_ns).

        ``tap``, when given, receives every stored message of that range, of every topic, in
        log-time order as it is read: one pass both copies a recording and yields its frames.
        With ``chunk_tap`` too (and ``copies_chunks``), a stored chunk lying wholly in the range
        goes to ``chunk_tap`` before its messages are read, and they skip ``tap``.
        """
        depth = self.roles.get("depth")
        if depth is None:
            topics = ", ".join(s.topic for s in self.streams) or "none"
            raise StreamError(self.path, f"no depth stream (topics: {topics})")
        return self._frames(depth.topic, start_ns, end_ns, tap, chunk_tap)

    def _stored(
        self,
        topics: list[str] | None,
        window: tuple[int | None, int | None],
        copy: tuple[int | None, int | None],
        chunk_tap: Callable[[StoredChunk], None] | None,
    ) -> Iterator[tuple[list[RawMessage], bool]]:
        """Stored messages in ``window`` in log-time order, in batches (a chunk's, or one),
        each with whether its chunk went to ``chunk_tap`` (chunks lying wholly in ``copy``)."""
        source = self._source
        if chunk_tap is None or not self.copies_chunks:
            for raw in source.read(topics, *window):
                yield [raw], False
            return
        assert isinstance(source, McapSource)
        for stored, messages in source.read_chunks(*window, *copy):
            if stored is not None:
                chunk_tap(stored)
            yield messages, stored is not None

    def _frames(
        self,
        depth_topic: str,
        start: int | None,
        end: int | None,
        tap: Callable[[RawMessage], None] | None,
        chunk_tap: Callable[[StoredChunk], None] | None,
    ) -> Iterator[Frame]:
        tolerance = self.tolerance_ns
        margin = tolerance + SYNC_MARGIN_NS
        role_of = {s.topic: role for role, s in self.roles.items()}
        index = 0
        if start is not None:
            times = self._source.channels[depth_topic].times
            index = int(np.searchsorted(times, start, side="left"))
        read_start = None if start is None else start - margin
        read_end = None if end is None else end + margin
        first = -1 if start is None else start  # log times are >= 0
        after = 1 << 64 if end is None else end
        pending: deque[_Pending] = deque()
        recent: dict[str, deque[_Candidate]] = {r: deque() for r in _SECONDARY}
        stored = self._stored(
            None if tap else list(role_of), (read_start, read_end), (start, end), chunk_tap
        )
        for batch, copied in stored:
            for raw in batch:
                now = raw.log_time_ns
                while pending and pending[0].candidate.log_time + margin < now:
                    yield self._finish(pending.popleft())
                in_range = first <= now < after
                if tap is not None and in_range and not copied:
                    tap(raw)
                role = role_of.get(raw.topic)
                if role is None or (role == "depth" and not in_range):
                    continue
                data = _unpack(raw.data, self.path, raw.topic)
                stamp = _header_stamp(data, self.encoding, self.path, raw.topic)
                item = _Candidate(stamp, now, data)
                if role == "depth":
                    entry = _Pending(item, index)
                    index += 1
                    for other, queue in recent.items():
                        for cand in queue:
                            if cand.log_time >= now - margin:
                                entry.offer(other, cand, tolerance)
                    pending.append(entry)
                    continue
                for entry in pending:
                    if abs(stamp - entry.candidate.stamp) <= tolerance:
                        entry.offer(role, item, tolerance)
                queue = recent[role]
                queue.append(item)
                while queue and queue[0].log_time < now - margin:
                    queue.popleft()
        while pending:
            yield self._finish(pending.popleft())

    def _finish(self, entry: _Pending) -> Frame:
        try:
            return self._build(entry)
        except RecordingError:
            raise
        except Exception as err:
            msg = f"frame {entry.index} cannot be decoded ({type(err).__name__}: {err})"
            raise DecodeError(self.path, msg, self.roles["depth"].topic) from err

    def _build(self, entry: _Pending) -> Frame:
        depth_topic = self.roles["depth"].topic
        message = self.decode(depth_topic, entry.candidate.data)
        depth = decode_image(message, depth_topic, self.path, role="depth")
        arrays: dict[str, Any] = {}
        for role in ("rgb", "labels"):
            if role in entry.best:
                topic = self.roles[role].topic
                decoded = self.decode(topic, entry.best[role][1].data)
                arrays[role] = decode_image(decoded, topic, self.path, role=role)
                if arrays[role].shape[:2] != depth.shape:
                    msg = f"{role} image is {arrays[role].shape[:2]}, depth {depth.shape}"
                    raise DecodeError(self.path, msg, topic)
        camera = self._camera(entry, depth.shape)
        truth: PeoplePoseList | None = None
        if "ground_truth" in entry.best:
            topic = self.roles["ground_truth"].topic
            truth = self._ground_truth(topic, entry.best["ground_truth"][1].data)
        return Frame(
            rgb=arrays.get("rgb"),
            depth=depth,
            camera=camera,
            labels=arrays.get("labels"),
            stamp_ns=entry.candidate.stamp,
            frame_id=str(message.header.frame_id),
            index=entry.index,
            ground_truth=truth,
            log_time_ns=entry.candidate.log_time,
        )

    def _ground_truth(self, topic: str, data: Payload) -> PeoplePoseList:
        """One ground-truth payload: read in place when its type is ours, else (and when that
        fails) through the typestore, which gives the errors."""
        if self._standard_truth:
            parsed = parse_pose_list(_unpack(data, self.path, topic), self.encoding)
            if parsed is not None:
                return parsed
        return pose_list_from_msg(self.decode(topic, data))

    @functools.cached_property
    def _standard_truth(self) -> bool:
        """Whether the ground-truth topic's PeoplePoseList (and every type in it) is defined as
        ours, both in the typestore that decodes it and in the file's own schema, if any."""
        channel = self._source.channels[self.roles["ground_truth"].topic]
        if channel.msgtype != PEOPLE_POSE_LIST:
            return False
        decoding = self._store
        if decoding is None or PEOPLE_POSE_LIST not in decoding.types:
            decoding = typestore(self.encoding)
        stores: list[Typestore | None] = [decoding]
        if channel.schema_data:
            stores.append(_file_typestore([channel], self.encoding))
        return all(
            s is not None and _defines_as_ours(s, self.encoding, PEOPLE_LAYOUT_TYPES)
            for s in stores
        )

    def _camera(self, entry: _Pending, shape: tuple[int, ...]) -> CameraModel:
        height, width = int(shape[0]), int(shape[1])
        info = self.roles.get("info")
        if info is None:
            return CameraModel.kinect_default(width, height)
        if "info" in entry.best:
            camera = self._camera_model(entry.best["info"][1].data, shape)
        else:
            camera = self._first_camera_model(shape)
        if (camera.height, camera.width) != (height, width):
            msg = f"CameraInfo is {camera.width}x{camera.height} but depth is {width}x{height}"
            raise DecodeError(self.path, msg, info.topic)
        return camera

    def _first_camera_model(self, shape: tuple[int, ...]) -> CameraModel:
        if self._first_camera is None:
            topic = self.roles["info"].topic
            first = next(self._source.read([topic], None, None))
            self._first_camera = self._camera_model(first.data, shape)
        return self._first_camera

    def _camera_model(self, data: Payload, shape: tuple[int, ...]) -> CameraModel:
        """The model of one CameraInfo payload; the last one is kept, keyed by its bytes past
        the header stamp (bytes 4-12 in CDR, 0-12 with the sequence number in ROS 1)."""
        key = (bytes(data[:4]) if self.encoding is Encoding.CDR else b"", bytes(data[12:]), shape)
        if self._last_camera is None or self._last_camera[0] != key:
            self._last_camera = (key, self._decode_camera_model(data, shape))
        return self._last_camera[1]

    def _decode_camera_model(self, data: Payload, shape: tuple[int, ...]) -> CameraModel:
        topic = self.roles["info"].topic
        msg = self.decode(topic, data)
        k = np.asarray(msg.K if hasattr(msg, "K") else msg.k, dtype=np.float64)
        width = int(msg.width) or int(shape[1])
        height = int(msg.height) or int(shape[0])
        if k.shape != (9,) or k[0] <= 0 or k[4] <= 0:
            log.warning(
                "%s [%s]: CameraInfo has no intrinsics, using Kinect defaults", self.path, topic
            )
            return CameraModel.kinect_default(width, height)
        return CameraModel(float(k[0]), float(k[4]), float(k[2]), float(k[5]), width, height)

    def close(self) -> None:
        """Release the files."""
        self._source.close()

    def __enter__(self) -> Recording:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def open_recording(
    path: str | Path,
    *,
    rgb_topic: str | None = None,
    depth_topic: str | None = None,
    info_topic: str | None = None,
    labels_topic: str | None = None,
    sync_tolerance_ns: int | None = None,
    peek: bool = False,
) -> Recording:
    """Open an ``.mcap`` file, a ROS 1 ``.bag`` or a ROS 2 bag folder.

    ``peek`` is for a look at the streams only (a plan's): an indexed MCAP then decompresses
    its first chunk just as far as the first images, and keeps none of it for reading frames.
    """
    source = open_source(Path(path))
    overrides = {"rgb": rgb_topic, "depth": depth_topic, "info": info_topic, "labels": labels_topic}
    try:
        return Recording(source, overrides, sync_tolerance_ns, peek)
    except BaseException:
        source.close()
        raise
