"""Foxglove SDK images and calibrations (``foxglove.RawImage``, ``foxglove.CompressedImage``,
``foxglove.CameraCalibration``) in protobuf or JSON, read with the schema the MCAP holds.

Each message becomes a view shaped like its sensor_msgs counterpart (``header.frame_id``,
``encoding``, ``step``, ``format``, ``K``...), so ``images.decode_image`` and the camera model
code take it as they take a ROS message. Foxglove's raw 16- and 32-bit images are little
endian. A message without a timestamp is stamped with its log time.
"""

from __future__ import annotations

import base64
import binascii
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

from peoplepose.errors import DecodeError
from peoplepose.io.messages import protobuf
from peoplepose.io.stored import Channel, Payload

RAW_IMAGE = "foxglove.RawImage"
COMPRESSED_IMAGE = "foxglove.CompressedImage"
CAMERA_CALIBRATION = "foxglove.CameraCalibration"
IMAGE_ANNOTATIONS = "foxglove.ImageAnnotations"
JSON = "json"
ENCODINGS = frozenset({protobuf.MESSAGE_ENCODING, JSON})
"""The message encodings of Foxglove SDK recordings that this module reads."""
TYPES = frozenset({RAW_IMAGE, COMPRESSED_IMAGE, CAMERA_CALIBRATION})

Getter = Callable[[str, Any], Any]
"""``get(field, default)``: one field of a decoded message, whatever its encoding."""


class Header(NamedTuple):
    """Where and when: the image's ``frame_id`` and stamp (None: the message has none)."""

    frame_id: str
    stamp_ns: int | None


class RawImageView(NamedTuple):
    """A foxglove.RawImage with the fields of a sensor_msgs/Image."""

    header: Header
    height: int
    width: int
    encoding: str
    is_bigendian: int
    step: int
    data: bytes


class CompressedImageView(NamedTuple):
    """A foxglove.CompressedImage with the fields of a sensor_msgs/CompressedImage."""

    header: Header
    format: str
    data: bytes


class CalibrationView(NamedTuple):
    """A foxglove.CameraCalibration with the fields of a sensor_msgs/CameraInfo (ROS 1 names)."""

    header: Header
    height: int
    width: int
    K: tuple[float, ...]


def is_foxglove(channel: Channel) -> bool:
    """Whether ``channel`` holds Foxglove images or calibrations this module reads."""
    return channel.msgtype in TYPES and channel.message_encoding in ENCODINGS


def _stamp(value: Any) -> int | None:
    """Nanoseconds of a google.protobuf.Timestamp or a JSON ``{sec, nsec}``; None if unset."""
    if value is None:
        return None
    if isinstance(value, dict):
        return int(value.get("sec", 0)) * 1_000_000_000 + int(value.get("nsec", 0))
    return int(value.seconds) * 1_000_000_000 + int(value.nanos)


def _header(get: Getter) -> Header:
    return Header(str(get("frame_id", "")), _stamp(get("timestamp", None)))


def _raw_image(get: Getter) -> RawImageView:
    return RawImageView(
        _header(get),
        int(get("height", 0)),
        int(get("width", 0)),
        str(get("encoding", "")),
        0,
        int(get("step", 0)),
        get("data", b""),
    )


def _compressed_image(get: Getter) -> CompressedImageView:
    return CompressedImageView(_header(get), str(get("format", "")), get("data", b""))


def _calibration(get: Getter) -> CalibrationView:
    k = tuple(float(v) for v in get("K", ()))
    return CalibrationView(_header(get), int(get("height", 0)), int(get("width", 0)), k)


VIEWS: dict[str, Callable[[Getter], Any]] = {
    RAW_IMAGE: _raw_image,
    COMPRESSED_IMAGE: _compressed_image,
    CAMERA_CALIBRATION: _calibration,
}


def _json_getter(data: Payload) -> Getter:
    """The fields of a JSON message; ``data`` (bytes in Foxglove's JSON) is base64 text."""
    fields = json.loads(bytes(data))
    if not isinstance(fields, dict):
        raise ValueError(f"a JSON message must be an object, got {type(fields).__name__}")

    def get(name: str, default: Any) -> Any:
        value = fields.get(name, default)
        if name == "data" and isinstance(value, str):
            try:
                return base64.b64decode(value, validate=True)
            except binascii.Error as err:
                raise ValueError(f"'data' is not base64 text ({err})") from err
        if name == "data" and not isinstance(value, bytes):
            raise ValueError(f"'data' must be base64 text, got {type(value).__name__}")
        return value

    return get


def _protobuf_reader(channel: Channel) -> Callable[[Payload], Getter]:
    cls = protobuf.message_class(channel.schema_name, channel.schema_data)

    def read(data: Payload) -> Getter:
        message = cls.FromString(data)  # takes a memoryview as it is: no copy
        return lambda name, default: protobuf.field(message, name, default)

    return read


READ_ERRORS = (*protobuf.PROTOBUF_ERRORS, AttributeError, OverflowError)
"""What reading a broken message raises (json.JSONDecodeError is a ValueError)."""


class FoxgloveDecoder:
    """The decoder of one Foxglove channel: payload -> view, and payload -> stamp; raises
    DecodeError naming the file and topic when the schema cannot be read or a payload does not
    hold its type."""

    def __init__(self, channel: Channel, path: Path) -> None:
        self.path = path
        self.channel = channel
        if channel.message_encoding == JSON:
            self._reader: Callable[[Payload], Getter] = _json_getter
        else:
            try:
                self._reader = _protobuf_reader(channel)
            except protobuf.PROTOBUF_ERRORS as err:
                msg = f"protobuf schema {channel.schema_name!r} cannot be read ({err})"
                raise DecodeError(path, msg, channel.topic) from err
        self._view = VIEWS[channel.msgtype]

    def _read(self, data: Payload, make: Callable[[Getter], Any]) -> Any:
        try:
            return make(self._reader(data))
        except READ_ERRORS as err:
            kind = f"{self.channel.message_encoding} {self.channel.msgtype}"
            msg = f"message is not a valid {kind} ({type(err).__name__}: {err})"
            raise DecodeError(self.path, msg, self.channel.topic) from err

    def __call__(self, data: Payload) -> Any:
        """The view of one payload."""
        return self._read(data, self._view)

    def stamp(self, data: Payload) -> int | None:
        """The timestamp of one payload in ns (None: it has none); its image data stays as read."""
        stamp: int | None = self._read(data, lambda get: _stamp(get("timestamp", None)))
        return stamp
