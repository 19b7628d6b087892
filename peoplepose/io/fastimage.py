"""Read a serialised sensor_msgs/Image without a general deserialiser, and without a copy.

Images are most of a recording's bytes; the generic typestore path copies every payload
into a new message object. ``parse_image`` reads the standard layout of the message in CDR
(ROS 2) or ROS 1 serialisation and points into the stored bytes. It returns None for anything
it does not recognise, so the caller falls back to the typestore, which gives the errors.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from peoplepose.io.msgs import Encoding
from peoplepose.io.raw import Payload

_U32_LE, _U32_BE = struct.Struct("<I"), struct.Struct(">I")


@dataclass(frozen=True)
class ImageHeader:
    """The std_msgs/Header of an image: its frame id (the stamp is read elsewhere)."""

    frame_id: str


@dataclass(frozen=True)
class ImageView:
    """The fields of a sensor_msgs/Image; ``data`` is a view into the stored message."""

    header: ImageHeader
    height: int
    width: int
    encoding: str
    is_bigendian: int
    step: int
    data: memoryview


class _Cursor:
    """Reads CDR or ROS 1 fields in order; CDR aligns each field relative to its payload."""

    def __init__(self, data: memoryview, start: int, cdr: bool, big: bool) -> None:
        self.data, self.pos, self.base, self.cdr = data, start, start, cdr
        self.u32 = _U32_BE if big else _U32_LE

    def uint32(self) -> int:
        if self.cdr:
            self.pos += -(self.pos - self.base) % 4
        value: int = self.u32.unpack_from(self.data, self.pos)[0]
        self.pos += 4
        return value

    def uint8(self) -> int:
        value = self.data[self.pos]
        self.pos += 1
        return value

    def skip(self, size: int) -> None:
        self.pos += size

    def block(self) -> memoryview:
        size = self.uint32()
        if self.pos + size > len(self.data):
            raise IndexError("field runs past the message")
        view = self.data[self.pos : self.pos + size]
        self.pos += size
        return view

    def string(self) -> str:
        raw = self.block()
        if self.cdr:
            if not raw or raw[-1] != 0:
                raise ValueError("CDR string without its terminating NUL")
            raw = raw[:-1]
        return bytes(raw).decode()


def parse_image(data: Payload, encoding: Encoding) -> ImageView | None:
    """The Image in ``data``, or None when it is not the standard layout."""
    view = memoryview(data)
    try:
        if encoding is Encoding.CDR:
            if len(view) < 4 or view[0] != 0 or view[1] not in (0, 1):
                return None
            cursor = _Cursor(view, 4, cdr=True, big=view[1] == 0)
            cursor.skip(8)
        else:
            cursor = _Cursor(view, 0, cdr=False, big=False)
            cursor.skip(12)
        frame_id = cursor.string()
        height, width = cursor.uint32(), cursor.uint32()
        image_encoding = cursor.string()
        is_bigendian = cursor.uint8()
        step = cursor.uint32()
        pixels = cursor.block()
    except (IndexError, ValueError, struct.error, UnicodeDecodeError):
        return None
    if cursor.pos != len(view) and not (encoding is Encoding.CDR and len(view) - cursor.pos < 4):
        return None
    return ImageView(
        ImageHeader(frame_id), height, width, image_encoding, is_bigendian, step, pixels
    )
