"""Read and write the primitive fields of a CDR (ROS 2) or ROS 1 serialised message in order.

CDR aligns each primitive to its size, counted from the payload start after the 4-byte
encapsulation header, and ends strings with a NUL; ROS 1 has no alignment, no NUL, and a
``uint32 seq`` first in std_msgs/Header. ``Cursor`` reads without a copy: a read past the end
raises IndexError or struct.error, a bad string ValueError (UnicodeDecodeError). ``Writer``
appends. The codecs of ``people`` and ``annotations`` are built on these two; the typestore
(``definitions.serialize``) is the reference they are tested against.
"""

from __future__ import annotations

import struct
from functools import cache
from typing import Any

from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.stored import Payload

CDR_LE = b"\x00\x01\x00\x00"
"""The encapsulation header of a little-endian CDR payload, as rosbags writes it."""
_ZEROS = tuple(bytes(n) for n in range(8))


@cache
def layout_struct(order: str, layout: str) -> struct.Struct:
    """The struct of ``layout`` in byte order ``order`` ("<" or ">"), made once."""
    return struct.Struct(order + layout)


@cache
def _prepared(order: str, cdr: bool) -> tuple[struct.Struct, struct.Struct, struct.Struct]:
    """The structs every cursor uses: uint32, a uint32 pair, a header's stamp (with the
    ROS 1 seq before it)."""
    stamp = "iI" if cdr else "IiI"
    return layout_struct(order, "I"), layout_struct(order, "II"), layout_struct(order, stamp)


class Cursor:
    """A read position in one serialised message."""

    __slots__ = ("_stamp", "_u32", "_u32_pair", "base", "cdr", "data", "order", "pos")

    def __init__(self, data: memoryview, start: int, cdr: bool, big: bool) -> None:
        self.data, self.pos, self.base, self.cdr = data, start, start, cdr
        self.order = ">" if big else "<"
        self._u32, self._u32_pair, self._stamp = _prepared(self.order, cdr)

    def layout(self, layout: str) -> struct.Struct:
        """The struct of ``layout`` in this message's byte order."""
        return layout_struct(self.order, layout)

    def uint8(self) -> int:
        value = self.data[self.pos]
        self.pos += 1
        return value

    def uint32(self) -> int:
        pos = self.pos
        if self.cdr:
            pos += -(pos - self.base) % 4
        self.pos = pos + 4
        value: int = self._u32.unpack_from(self.data, pos)[0]
        return value

    def uint32_pair(self) -> tuple[int, int]:
        """Two uint32 fields (one prepared struct: an image has two such pairs)."""
        pos = self.pos
        if self.cdr:
            pos += -(pos - self.base) % 4
        self.pos = pos + 8
        pair: tuple[int, int] = self._u32_pair.unpack_from(self.data, pos)
        return pair

    def fields(self, layout: str, align: int) -> tuple[Any, ...]:
        """Consecutive fields of the struct ``layout``, aligned as its first field (``align``
        bytes); CDR then needs no padding inside it (e.g. ``7d2f``)."""
        pos = self.pos
        if self.cdr:
            pos += -(pos - self.base) % align
        found = layout_struct(self.order, layout)
        self.pos = pos + found.size
        values: tuple[Any, ...] = found.unpack_from(self.data, pos)
        return values

    def take(self, size: int) -> memoryview:
        """The next ``size`` bytes, as a view into the message."""
        start = self.pos
        end = start + size
        if end > len(self.data):
            raise IndexError("field runs past the message")
        self.pos = end
        return self.data[start:end]

    def string(self) -> str:
        """A UTF-8 string (its NUL checked and dropped in CDR)."""
        data, pos, cdr = self.data, self.pos, self.cdr
        if cdr:
            pos += -(pos - self.base) % 4
        start = pos + 4
        end = start + self._u32.unpack_from(data, pos)[0]
        if end > len(data):
            raise IndexError("string runs past the message")
        self.pos = end
        if cdr:
            if end == start or data[end - 1] != 0:
                raise ValueError("CDR string without its terminating NUL")
            end -= 1
        return str(data[start:end], "utf-8")

    def strings(self) -> list[str]:
        """A string[] sequence."""
        return [self.string() for _ in range(self.uint32())]

    def header(self) -> tuple[int, str]:
        """A std_msgs/Header: (stamp in ns, frame id)."""
        pos = self.pos
        if self.cdr:
            pos += -(pos - self.base) % 4
        stamp = self._stamp.unpack_from(self.data, pos)
        self.pos = pos + self._stamp.size
        return stamp[-2] * 1_000_000_000 + stamp[-1], self.string()

    def at_end(self) -> bool:
        """Whether the message ends here (CDR allows up to 3 bytes of final padding)."""
        left = len(self.data) - self.pos
        return left == 0 or (self.cdr and 0 < left < 4)


def message_cursor(data: Payload, encoding: Encoding) -> Cursor | None:
    """A cursor at the first field of a serialised message; None when a CDR payload lacks a
    plain little- or big-endian encapsulation header."""
    view = memoryview(data)
    if encoding is Encoding.ROS1:
        return Cursor(view, 0, cdr=False, big=False)
    if len(view) < 4 or view[0] != 0 or view[1] not in (0, 1):
        return None
    return Cursor(view, 4, cdr=True, big=view[1] == 0)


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
