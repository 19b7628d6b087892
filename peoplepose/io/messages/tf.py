"""tf2_msgs/TFMessage (and ROS 1 tf/tfMessage, the same layout): read and written directly.

A TFMessage is a ``geometry_msgs/TransformStamped[] transforms``; each transform gives the
pose of ``child_frame_id`` in ``header.frame_id`` (its parent) at ``header.stamp``:
``p_parent = R(rotation) @ p_child + translation``. ``parse_tf`` reads CDR (ROS 2) or ROS 1
bytes with ``cdr.Cursor`` and checks what tf2 itself refuses (empty or equal frame ids,
numbers that are not finite, a rotation that is no unit quaternion); it raises ValueError
saying what is wrong. ``serialize_tf`` writes the layout with ``cdr.Writer``; the tests prove
both equal to the typestore's (de)serialisation.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

from peoplepose.io.messages.cdr import Writer, message_cursor
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.stored import Payload

TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TF_TYPES = frozenset({TF_MESSAGE, "tf/msg/tfMessage"})
"""The message types that hold transforms (ROS 2, ROS 1 tf2, ROS 1 tf), normalised names."""
QUATERNION_SLACK = 0.1  # tf2 warns on a quaternion whose norm is off 1 by more than 0.01


@dataclass(frozen=True, slots=True)
class Transform:
    """One transform: the pose of ``child`` in ``parent`` at ``stamp_ns`` (frame names without
    a leading slash), ``rotation`` a unit quaternion (x, y, z, w)."""

    parent: str
    child: str
    stamp_ns: int
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def frame_name(name: str) -> str:
    """A tf frame name as tf2 compares it: without the leading slash ROS 1 tf allowed."""
    return name.lstrip("/")


def _checked(parent: str, child: str, stamp: int, values: tuple[float, ...]) -> Transform:
    parent, child = frame_name(parent), frame_name(child)
    if not parent or not child:
        raise ValueError(f"a transform with an empty frame id ({parent!r} -> {child!r})")
    if parent == child:
        raise ValueError(f"a transform of frame {child!r} to itself")
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"a transform {parent!r} -> {child!r} with a value that is not finite")
    norm = math.sqrt(sum(v * v for v in values[3:]))
    if abs(norm - 1.0) > QUATERNION_SLACK:
        raise ValueError(f"transform {parent!r} -> {child!r}: rotation of norm {norm:.3g}")
    x, y, z, w = (v / norm for v in values[3:])
    return Transform(parent, child, stamp, (values[0], values[1], values[2]), (x, y, z, w))


def parse_tf(data: Payload, encoding: Encoding) -> list[Transform]:
    """The transforms of one serialised TFMessage; ValueError naming what is wrong."""
    cursor = message_cursor(data, encoding)
    if cursor is None:
        raise ValueError("no CDR encapsulation header")
    found = []
    try:
        for _ in range(cursor.uint32()):
            stamp, parent = cursor.header()
            child = cursor.string()
            values = cursor.fields("7d", 8)
            found.append(_checked(parent, child, stamp, values))
    except (IndexError, struct.error) as err:
        raise ValueError(f"truncated TFMessage ({err})") from err
    except UnicodeDecodeError as err:
        raise ValueError(f"a frame id that is not UTF-8 ({err})") from err
    if not cursor.at_end():
        raise ValueError(f"{len(cursor.data) - cursor.pos} bytes past the end of the TFMessage")
    return found


def serialize_tf(transforms: list[Transform], encoding: Encoding) -> bytes:
    """One TFMessage of ``transforms`` in little-endian CDR or ROS 1."""
    writer = Writer(encoding)
    writer.uint32(len(transforms))
    for t in transforms:
        writer.header(t.stamp_ns, t.parent)
        writer.string(t.child)
        writer.fields("7d", 8, *t.translation, *t.rotation)
    return writer.finish()
