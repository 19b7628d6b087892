"""Serialise a PeoplePoseList (and, through ``Writer``, its image annotations) without
rosbags message objects.

Every frame writes, per detector, a people_msgs/PeoplePoseList and a
foxglove_msgs/ImageAnnotations; building the rosbags message objects and running the
typestore's serialiser costs tens of microseconds a message. ``pose_list_bytes`` and
``pipeline.annotations.annotations_bytes`` write the same bytes with ``struct``, straight
from the in-memory types. This is no general serialiser: it knows only the standard layouts (see
``msgs.PEOPLE_POSE_LIST_MSG`` and ``msgs.FOXGLOVE_MSGS``) in little-endian CDR and ROS 1,
and the typestore (``msgs.serialize``) remains the reference it is tested against.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
import numpy.typing as npt

from peoplepose.io.msgs import Encoding, clip_int16, crop_pixels
from peoplepose.io.wire import layout_struct
from peoplepose.people import PeoplePose, PeoplePoseList

CDR_LE = b"\x00\x01\x00\x00"
"""The encapsulation header of a little-endian CDR payload, as rosbags writes it."""

_ZEROS = tuple(bytes(n) for n in range(8))
_U32 = struct.Struct("<I")


class Writer:
    """An append position in one serialised message: CDR aligns each primitive to its size,
    counted from the payload start after the encapsulation header, and ends strings with a
    NUL; ROS 1 has neither, and a ``uint32 seq`` first in std_msgs/Header.

    A *block* is a run of fields that starts 4-aligned and holds nothing aligned to more
    (a std_msgs/Header, a sensor_msgs/Image): its bytes are the same at any 4-aligned
    position, so a message that repeats one writes it once and copies it.
    """

    __slots__ = ("buf", "cdr", "start")

    def __init__(self, encoding: Encoding) -> None:
        self.cdr = encoding is Encoding.CDR
        self.buf = bytearray(CDR_LE if self.cdr else b"")
        self.start = len(self.buf)

    def align(self, size: int) -> None:
        """Pad before a field of ``size`` bytes (nothing in ROS 1)."""
        if self.cdr:
            self.buf += _ZEROS[(self.start - len(self.buf)) % size]

    def fields(self, layout: str, align: int, *values: Any) -> None:
        """Consecutive fields of the struct ``layout`` in one call, aligned as its first field
        (``align`` bytes); CDR then needs no padding inside it (e.g. ``7d2f``)."""
        buf = self.buf
        if self.cdr:
            buf += _ZEROS[(self.start - len(buf)) % align]
        buf += layout_struct("<", layout).pack(*values)

    def uint8(self, value: int) -> None:
        self.buf.append(value)

    def uint32(self, value: int) -> None:
        self.align(4)
        self.buf += _U32.pack(value)

    def raw(self, data: bytes | memoryview) -> None:
        """Bytes as they are (the contents of a uint8[] whose length is written)."""
        self.buf += data

    def string(self, text: str) -> None:
        """A UTF-8 string (NUL-terminated in CDR)."""
        data = text.encode()
        self.uint32(len(data) + self.cdr)
        self.buf += data
        if self.cdr:
            self.buf.append(0)

    def strings(self, texts: list[str]) -> None:
        """A string[] sequence."""
        self.uint32(len(texts))
        for text in texts:
            self.string(text)

    def time(self, sec: int, nanosec: int) -> None:
        """A builtin_interfaces/Time (ROS 1 ``time``)."""
        self.fields("iI", 4, sec, nanosec)

    def header(self, stamp_ns: int, frame_id: str) -> bytes:
        """A std_msgs/Header (seq 0 in ROS 1); returns its bytes, a block."""
        self.align(4)
        begin = len(self.buf)
        sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
        if self.cdr:
            self.time(sec, nanosec)
        else:
            self.fields("IiI", 4, 0, sec, nanosec)
        self.string(frame_id)
        return bytes(self.buf[begin:])

    def block(self, data: bytes) -> None:
        """A block's bytes, written before, again."""
        self.align(4)
        self.buf += data

    def body(self) -> bytes:
        """What was written, without the encapsulation header: a block when it began as one."""
        return bytes(self.buf[self.start :])

    def finish(self) -> bytes:
        """The message (rosbags adds no final padding)."""
        return bytes(self.buf)


def _image(writer: Writer, array: npt.NDArray[Any] | None, header: bytes) -> None:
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


def _empty_image(encoding: Encoding, header: bytes) -> bytes:
    """The block of an empty sensor_msgs/Image (a pose without crops has three)."""
    writer = Writer(encoding)
    _image(writer, None, header)
    return writer.body()


def _pose(writer: Writer, person: PeoplePose, header: bytes, empty: bytes) -> None:
    """One people_msgs/PeoplePose, its header (and its crops') the list's."""
    writer.block(header)
    writer.fields(
        "7d2f",
        8,
        *person.position,
        *person.orientation,
        float(person.confidence),
        float(person.std_dev),
    )
    for crop in (person.rgb, person.depth, person.user):
        if crop is None:
            writer.block(empty)
        else:
            _image(writer, crop, header)
    writer.fields("2h", 2, clip_int16(person.offset_x), clip_int16(person.offset_y))
    writer.strings(list(person.attributes.keys()))
    writer.strings(list(person.attributes.values()))
    writer.string(person.person_name)


def pose_list_bytes(people: PeoplePoseList, encoding: Encoding) -> bytes:
    """``serialize(pose_list_to_msg(people, encoding), PEOPLE_POSE_LIST, encoding)``."""
    writer = Writer(encoding)
    header = writer.header(people.stamp_ns, people.frame_id)
    writer.string(people.method)
    writer.uint32(len(people.poses))
    empty = _empty_image(encoding, header) if people.poses else b""
    for person in people.poses:
        _pose(writer, person, header, empty)
    return writer.finish()
