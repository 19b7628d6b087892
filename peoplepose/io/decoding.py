"""Decode a recording's stored payloads: message-level zstd, header stamps, and a deserialiser
per topic from the file's own schemas (the package's typestore where they define nothing)."""

from __future__ import annotations

import functools
import struct
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import zstandard
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from peoplepose.errors import DecodeError
from peoplepose.io.discovery import CAMERA_INFO, COMPRESSED, IMAGE
from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding, typestore
from peoplepose.io.messages.foxglove import FoxgloveDecoder, is_foxglove
from peoplepose.io.messages.image import IMAGE_LAYOUT_TYPES, parse_image
from peoplepose.io.messages.people import PEOPLE_LAYOUT_TYPES
from peoplepose.io.stored import Channel, Payload

ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"
MAX_MESSAGE_BYTES = 512 * 2**20
DESERIALISE_ERRORS = (SerdeError, TypesysError, struct.error, ValueError, IndexError)
"""What rosbags' deserialisers raise on bytes that do not hold the type they are read as."""
_STAMP_LITTLE, _STAMP_BIG = struct.Struct("<iI"), struct.Struct(">iI")


def unpack(data: Payload, path: Path, topic: str) -> Payload:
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


def header_stamp(data: Payload, encoding: Encoding, path: Path, topic: str) -> int:
    """The header stamp of a message whose first field is std_msgs/Header, without decoding."""
    if len(data) < 12:
        raise DecodeError(path, f"message of {len(data)} bytes is too short for a header", topic)
    stamp = _STAMP_BIG if encoding is Encoding.CDR and data[1] == 0 else _STAMP_LITTLE
    sec, nsec = stamp.unpack_from(data, 4)
    return int(sec) * 1_000_000_000 + int(nsec)


def file_typestore(channels: Iterable[Channel], encoding: Encoding) -> Typestore | None:
    """A typestore with the types of these channels registered from their embedded schemas;
    None when a schema does not parse or contradicts another."""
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
    except (TypesysError, UnicodeDecodeError):
        return None
    return store


def defines_as_ours(store: Typestore | None, encoding: Encoding, names: tuple[str, ...]) -> bool:
    """Whether ``store`` defines every type of ``names`` as this package's typestore does."""
    ours = typestore(encoding).fielddefs
    return store is not None and all(store.fielddefs.get(n) == ours[n] for n in names)


class Decoders:
    """One deserialiser per topic of a recording, made on first use."""

    def __init__(self, path: Path, channels: dict[str, Channel], encoding: Encoding) -> None:
        self.path = path
        self.encoding = encoding
        self._channels = channels
        self._decoders: dict[str, Callable[[Payload], Any]] = {}
        self._standard: dict[str, bool] = {}
        self._foxglove: dict[str, FoxgloveDecoder | None] = {}
        self.store = file_typestore(
            [c for c in channels.values() if c.msgtype in (IMAGE, COMPRESSED, CAMERA_INFO)],
            encoding,
        )

    def store_for(self, msgtype: str) -> Typestore:
        """The typestore that decodes ``msgtype``: the file's own, else the package's."""
        store = self.store
        if store is None or msgtype not in store.types:
            store = typestore(self.encoding)
        return store

    def _foxglove_decoder(self, topic: str) -> FoxgloveDecoder | None:
        """The decoder of a Foxglove SDK image or calibration topic; None for other topics."""
        if topic not in self._foxglove:
            channel = self._channels[topic]
            found = FoxgloveDecoder(channel, self.path) if is_foxglove(channel) else None
            self._foxglove[topic] = found
        return self._foxglove[topic]

    def stamp(self, topic: str, data: Payload, log_time_ns: int) -> int:
        """The stamp of one payload (zstd undone): its header's, or a Foxglove message's
        timestamp (its log time when it has none)."""
        foxglove = self._foxglove_decoder(topic)
        if foxglove is None:
            return header_stamp(data, self.encoding, self.path, topic)
        stamp = foxglove.stamp(data)
        return log_time_ns if stamp is None else stamp

    def _decoder(self, topic: str) -> Callable[[Payload], Any]:
        foxglove = None if topic in self._decoders else self._foxglove_decoder(topic)
        if foxglove is not None:
            self._decoders[topic] = foxglove
        if topic not in self._decoders:
            msgtype = self._channels[topic].msgtype
            store = self.store_for(msgtype)
            if msgtype not in store.types:
                msg = f"no definition for message type {msgtype!r}"
                raise DecodeError(self.path, msg, topic)
            if self.encoding is Encoding.ROS1:
                decode = store.deserialize_ros1
            else:
                decode = store.deserialize_cdr
            encoding = self.encoding
            if msgtype == IMAGE and defines_as_ours(store, encoding, IMAGE_LAYOUT_TYPES):
                self._decoders[topic] = lambda data: (
                    parse_image(data, encoding) or decode(bytes(data), msgtype)
                )
            else:
                self._decoders[topic] = lambda data: decode(bytes(data), msgtype)
        return self._decoders[topic]

    def decode(self, topic: str, data: Payload) -> Any:
        """Deserialise one stored payload of ``topic`` (message-level zstd undone); raises
        DecodeError naming the file and topic when the bytes do not hold its type."""
        payload = unpack(data, self.path, topic)
        try:
            return self._decoder(topic)(payload)
        except DESERIALISE_ERRORS as err:
            msg = f"message cannot be decoded ({type(err).__name__}: {err})"
            raise DecodeError(self.path, msg, topic) from err

    def standard_people(self, topic: str) -> bool:
        """Whether ``topic`` is a PeoplePoseList whose type (and every type in it) is defined as
        ours, both in the typestore that decodes it and in the file's own schema, if any."""
        if topic not in self._standard:
            channel = self._channels[topic]
            stores: list[Typestore | None] = [self.store_for(PEOPLE_POSE_LIST)]
            if channel.schema_data:
                stores.append(file_typestore([channel], self.encoding))
            self._standard[topic] = channel.msgtype == PEOPLE_POSE_LIST and all(
                defines_as_ours(s, self.encoding, PEOPLE_LAYOUT_TYPES) for s in stores
            )
        return self._standard[topic]
