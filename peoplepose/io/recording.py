"""Open any recording, find its RGB-D streams, and stream synchronised Frames from it."""

from __future__ import annotations

import logging
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from peoplepose.errors import DecodeError, StreamError
from peoplepose.frame import CameraModel, Frame
from peoplepose.io.decoding import DESERIALISE_ERRORS, Decoders, unpack
from peoplepose.io.discovery import (
    COMPRESSED,
    IMAGE,
    StreamInfo,
    choose_roles,
    ros_kind,
    tf_roles,
)
from peoplepose.io.formats import FileRecords, Source, open_source
from peoplepose.io.formats.source import StoredBatch
from peoplepose.io.images import decode_image
from peoplepose.io.messages import foxglove
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.people import parse_pose_list, pose_list_from_msg
from peoplepose.io.stored import Channel, Payload, RawMessage
from peoplepose.io.sync import (
    SYNC_MARGIN_NS,
    TF_ROLE,
    Candidate,
    Pairing,
    pairings,
    read_window,
)
from peoplepose.io.tf_floors import TfFloors
from peoplepose.people import PeoplePoseList

__all__ = ["RawMessage", "Recording", "StreamInfo", "open_recording"]

log = logging.getLogger(__name__)

DEFAULT_TOLERANCE_NS = 50_000_000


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
        self.encoding = self._encoding(channels)
        self._decoders = Decoders(self.path, channels, self.encoding)
        image_encodings = self._first_encodings(channels, peek)
        table = {t: (c.msgtype, image_encodings[t], len(c.times)) for t, c in channels.items()}
        chosen = choose_roles(self.path, table, overrides)
        ros = (Encoding.CDR.value, Encoding.ROS1.value)
        tf_topics = tf_roles(
            {t: (c.msgtype, len(c.times)) for t, c in channels.items() if c.message_encoding in ros}
        )
        self._pose = TfFloors(source, tf_topics) if tf_topics else None
        self._tf_topic = tf_topics.get(TF_ROLE)
        role_of = {topic: role for role, topic in (chosen | tf_topics).items()}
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
        """The ROS encoding of the recording's messages; CDR (the output's) where it has no
        ROS channel: its channels in other encodings are only copied."""
        found = {c.message_encoding for c in channels.values() if len(c.times)}
        for enc in (Encoding.CDR, Encoding.ROS1):
            if enc.value in found:
                return enc
        return Encoding.CDR  # no ROS channel (e.g. a Foxglove SDK recording): people go in CDR

    def decode(self, topic: str, data: Payload) -> Any:
        """Deserialise one stored payload of ``topic`` (message-level zstd undone); raises
        DecodeError naming the file and topic when it does not hold its type."""
        return self._decoders.decode(topic, data)

    def _first_encodings(self, channels: dict[str, Channel], peek: bool) -> dict[str, str | None]:
        """The encoding (or format) of the first message of each image topic (``peek``: see
        ``open_recording``)."""
        images = [
            t
            for t, c in channels.items()
            if ros_kind(c.msgtype) in (IMAGE, COMPRESSED)
            and (
                c.message_encoding in (Encoding.CDR.value, Encoding.ROS1.value)
                or foxglove.is_foxglove(c)
            )
            and len(c.times)
        ]
        found: dict[str, str | None] = dict.fromkeys(channels)
        for topic, raw in self._source.first_messages(images, peek).items():
            message = self.decode(topic, raw.data)
            compressed = ros_kind(channels[topic].msgtype) == COMPRESSED
            found[topic] = str(message.format if compressed else message.encoding)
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
        """Every stored channel with its wire format, schema and metadata, sorted by topic
        (a topic may have several channels: by id)."""
        return sorted(self._source.stored_channels, key=lambda c: (c.topic, c.channel_id or 0))

    def time_range(self) -> tuple[int, int]:
        """First and last log time of the recording, ns ((0, 0) without messages)."""
        used = [s for s in self.streams if s.count]
        if not used:
            return 0, 0
        return min(s.first_ns for s in used), max(s.last_ns for s in used)

    def messages(
        self, start_ns: int | None = None, end_ns: int | None = None
    ) -> Iterator[RawMessage]:
        """Every message with log time in [start_ns, end_ns), in log-time order, as stored;
        raises RecordingError naming the file when its bytes are broken."""
        return self._source.read(None, start_ns, end_ns)

    @property
    def copies_chunks(self) -> bool:
        """Whether ``stored`` hands out whole stored chunks (an indexed MCAP whose chunks do
        not overlap in time), so that a copy of the recording can take them as they are."""
        return self._source.copies_chunks

    def file_records(self) -> FileRecords:
        """An MCAP input's metadata and attachment records (none from a bag)."""
        return self._source.file_records()

    def _depth_topic(self) -> str:
        depth = self.roles.get("depth")
        if not any(s.count for s in self.streams):
            raise StreamError(self.path, "empty recording: it holds no messages")
        if depth is None:
            topics = ", ".join(s.topic for s in self.streams) or "none"
            raise StreamError(self.path, f"no depth stream (topics: {topics})")
        return depth.topic

    def stored(
        self, start_ns: int | None = None, end_ns: int | None = None, every_topic: bool = True
    ) -> Iterator[StoredBatch]:
        """The stored messages that the frames whose depth log time is in [start_ns, end_ns)
        are made of, in log-time order and in batches (a stored chunk's, or one message).

        The range read is wider by the sync margin; a batch carries its stored chunk when the
        chunk lies wholly in [start_ns, end_ns) (only where ``copies_chunks``), else None.
        ``every_topic=False`` reads only the topics that have a role. Give the batches (or a
        pass over them that copies them somewhere) to ``frames``. Raises RecordingError.
        """
        self._depth_topic()
        window = read_window(start_ns, end_ns, self.tolerance_ns + SYNC_MARGIN_NS)
        topics = None if every_topic else [s.topic for s in self.roles.values()]
        if topics is not None and self._tf_topic is not None:
            topics.append(self._tf_topic)
        return self._source.batches(topics, window, (start_ns, end_ns))

    def frames(
        self,
        start_ns: int | None = None,
        end_ns: int | None = None,
        stored: Iterable[StoredBatch] | None = None,
    ) -> Iterator[Frame]:
        """Synchronised Frames whose depth message log time is in [start_ns, end_ns), made
        from ``stored`` (``self.stored(start_ns, end_ns)``'s batches; read here when None).

        Raises StreamError without a depth stream, DecodeError (naming the file and topic)
        for a message that does not decode, RecordingError for broken bytes.
        """
        depth_topic = self._depth_topic()
        if stored is None:
            stored = self.stored(start_ns, end_ns, every_topic=False)
        index = 0
        if start_ns is not None:
            times = self._source.channels[depth_topic].times
            index = int(np.searchsorted(times, start_ns, side="left"))
        role_of = {s.topic: role for role, s in self.roles.items()}
        if self._tf_topic is not None:
            role_of[self._tf_topic] = TF_ROLE
        found = pairings(
            stored, role_of, (start_ns, end_ns), self.tolerance_ns, index, self._candidate
        )
        return (self._finish(pairing) for pairing in found)

    def _candidate(self, topic: str, log_time: int, data: Payload) -> Candidate:
        payload = unpack(data, self.path, topic)
        if topic == self._tf_topic and self._pose is not None:
            return Candidate(log_time, log_time, payload, self._pose.transforms(topic, payload))
        return Candidate(self._decoders.stamp(topic, payload, log_time), log_time, payload)

    def _finish(self, pairing: Pairing) -> Frame:
        try:
            return self._build(pairing)
        except DESERIALISE_ERRORS as err:
            msg = f"frame {pairing.index} cannot be decoded ({type(err).__name__}: {err})"
            raise DecodeError(self.path, msg, self.roles["depth"].topic) from err

    def _build(self, pairing: Pairing) -> Frame:
        depth_topic = self.roles["depth"].topic
        message = self.decode(depth_topic, pairing.depth.data)
        depth = decode_image(message, depth_topic, self.path, role="depth")
        arrays: dict[str, Any] = {}
        for role in ("rgb", "labels"):
            data = pairing.message(role)
            if data is not None:
                topic = self.roles[role].topic
                arrays[role] = decode_image(self.decode(topic, data), topic, self.path, role=role)
                if arrays[role].shape[:2] != depth.shape:
                    msg = f"{role} image is {arrays[role].shape[:2]}, depth {depth.shape}"
                    raise DecodeError(self.path, msg, topic)
        camera = self._camera(pairing, depth.shape)
        truth_data = pairing.message("ground_truth")
        truth = None if truth_data is None else self._ground_truth(truth_data)
        frame_id = str(message.header.frame_id)
        tf_floor = None
        if self._pose is not None:
            tf_floor = self._pose.floor(frame_id, pairing.depth.stamp, pairing.tf)
        return Frame(
            rgb=arrays.get("rgb"),
            depth=depth,
            camera=camera,
            labels=arrays.get("labels"),
            stamp_ns=pairing.depth.stamp,
            frame_id=frame_id,
            index=pairing.index,
            ground_truth=truth,
            log_time_ns=pairing.depth.log_time,
            tf_floor=tf_floor,
        )

    def _ground_truth(self, data: Payload) -> PeoplePoseList:
        """One ground-truth payload: read in place when its type is ours, else (and when that
        fails) through the typestore, which gives the errors."""
        topic = self.roles["ground_truth"].topic
        if self._decoders.standard_people(topic):
            parsed = parse_pose_list(data, self.encoding)
            if parsed is not None:
                return parsed
        return pose_list_from_msg(self.decode(topic, data))

    def _camera(self, pairing: Pairing, shape: tuple[int, ...]) -> CameraModel:
        height, width = int(shape[0]), int(shape[1])
        info = self.roles.get("info")
        if info is None:
            return CameraModel.kinect_default(width, height)
        data = pairing.message("info")
        camera = (
            self._first_camera_model(shape) if data is None else self._camera_model(data, shape)
        )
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
        if foxglove.is_foxglove(self._source.channels[self.roles["info"].topic]):
            key = (b"", bytes(data), shape)  # a Foxglove stamp is not at bytes 4-12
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

    def __exit__(self, *exc_info: object) -> None:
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
    Raises FileNotFoundError for a missing path, RecordingError (naming the file) for one
    that is no recording or is broken, StreamError when a chosen topic is missing or unusable.
    """
    source = open_source(Path(path))
    overrides = {"rgb": rgb_topic, "depth": depth_topic, "info": info_topic, "labels": labels_topic}
    try:
        return Recording(source, overrides, sync_tolerance_ns, peek)
    except BaseException:
        source.close()
        raise
