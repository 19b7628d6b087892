"""Read a serialised sensor_msgs/Image without a general deserialiser, and without a copy.

Images are most of a recording's bytes; the generic typestore path copies every payload
into a new message object. ``parse_image`` reads the standard layout of the message in CDR
(ROS 2) or ROS 1 serialisation and points into the stored bytes. It returns None for anything
it does not recognise, so the caller falls back to the typestore, which gives the errors.
"""

from __future__ import annotations

import struct
from typing import NamedTuple

from peoplepose.io.msgs import Encoding
from peoplepose.io.raw import Payload
from peoplepose.io.wire import Cursor, message_cursor

IMAGE_LAYOUT_TYPES = ("sensor_msgs/msg/Image", "std_msgs/msg/Header")
"""The message types whose standard definitions (in ``msgs.typestore``) this reader assumes."""


class ImageHeader(NamedTuple):
    """The std_msgs/Header of an image: its frame id (the stamp is read elsewhere)."""

    frame_id: str


class ImageView(NamedTuple):
    """The fields of a sensor_msgs/Image; ``data`` is a view into the stored message."""

    header: ImageHeader
    height: int
    width: int
    encoding: str
    is_bigendian: int
    step: int
    data: memoryview


def read_image(cursor: Cursor) -> ImageView:
    """The Image at ``cursor`` (a whole message, or a field of one)."""
    _, frame_id = cursor.header()
    height, width = cursor.uint32_pair()
    encoding = cursor.string()
    is_bigendian = cursor.uint8()
    step, size = cursor.uint32_pair()
    data = cursor.take(size)
    return ImageView(ImageHeader(frame_id), height, width, encoding, is_bigendian, step, data)


def parse_image(data: Payload, encoding: Encoding) -> ImageView | None:
    """The Image in ``data``, or None when it is not the standard layout."""
    cursor = message_cursor(data, encoding)
    if cursor is None:
        return None
    try:
        image = read_image(cursor)
    except (IndexError, ValueError, struct.error):
        return None
    return image if cursor.at_end() else None
