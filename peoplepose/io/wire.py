"""Read the fields of a CDR (ROS 2) or ROS 1 serialised message in order, without a copy.

CDR aligns each primitive to its size, counted from the payload start after the 4-byte
encapsulation header, and ends strings with a NUL; ROS 1 has no alignment, no NUL, and a
``uint32 seq`` first in std_msgs/Header. A read past the end raises IndexError or struct.error,
a bad string ValueError (UnicodeDecodeError).
"""

from __future__ import annotations

import struct
from functools import cache

from peoplepose.io.msgs import Encoding
from peoplepose.io.raw import Payload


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
