"""sensor_msgs/Image: read without a copy, and written for the crops of a PeoplePose.

Images are most of a recording's bytes; the generic typestore path copies every payload
into a new message object. ``parse_image`` reads the standard layout of the message in CDR
(ROS 2) or ROS 1 serialisation and points into the stored bytes. It returns None for anything
it does not recognise, so the caller falls back to the typestore, which gives the errors.
``crop_pixels`` / ``write_image`` and ``image_crop`` are a person's crop out and back in.
"""

from __future__ import annotations

import struct
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from peoplepose.io.messages.cdr import Cursor, Writer, message_cursor
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.stored import Payload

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


def crop_pixels(array: npt.NDArray[Any]) -> tuple[str, int, npt.NDArray[Any]]:
    """The sensor_msgs/Image encoding of a PeoplePose crop, its row step in bytes and its
    pixels, contiguous: HxWx3 -> rgb8, float32 -> 32FC1 (little-endian), else mono8.

    The step is the width's bytes, not ``strides[0]``: numpy calls a one-row view of a wider
    image contiguous and keeps its long row stride."""
    if array.ndim == 3:
        encoding, pixels = "rgb8", np.ascontiguousarray(array, np.uint8)
    elif array.dtype == np.float32:
        encoding, pixels = "32FC1", np.ascontiguousarray(array, "<f4")
    else:
        encoding, pixels = "mono8", np.ascontiguousarray(array, np.uint8)
    return encoding, pixels.nbytes // max(1, pixels.shape[0]), pixels


def image_crop(image: Any) -> npt.NDArray[Any] | None:
    """The pixels of a PeoplePose crop (an Image with its fields), or None when it is empty."""
    if image.height == 0 or image.width == 0:
        return None
    data = np.asarray(image.data, np.uint8)
    shape = (int(image.height), int(image.width))
    step = int(image.step)
    rows = data[: shape[0] * step].reshape(shape[0], step)
    if image.encoding == "rgb8":
        return rows[:, : shape[1] * 3].reshape(*shape, 3).copy()
    if image.encoding == "32FC1":
        order = ">f4" if image.is_bigendian else "<f4"
        return rows[:, : shape[1] * 4].copy().view(order).astype(np.float32)
    return rows[:, : shape[1]].copy()


def write_image(writer: Writer, array: npt.NDArray[Any] | None, header: bytes) -> None:
    """A sensor_msgs/Image of one crop (an empty one for None)."""
    writer.block(header)
    if array is None:
        writer.fields("II", 4, 0, 0)
        writer.string("")
        writer.uint8(0)
        writer.fields("II", 4, 0, 0)
        return
    encoding, step, pixels = crop_pixels(array)
    writer.fields("II", 4, *pixels.shape[:2])
    writer.string(encoding)
    writer.uint8(0)
    writer.fields("II", 4, step, pixels.nbytes)
    writer.raw(pixels.reshape(-1).view(np.uint8).data)


def empty_image(encoding: Encoding, header: bytes) -> bytes:
    """The block of an empty sensor_msgs/Image (a pose without crops has three)."""
    writer = Writer(encoding)
    write_image(writer, None, header)
    return writer.body()
