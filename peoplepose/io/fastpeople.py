"""Read a serialised people_msgs/PeoplePoseList without a general deserialiser.

Ground truth comes with every frame of a recording; the typestore builds a message object
(copying each crop's pixels) that ``pose_list_from_msg`` then converts. ``parse_pose_list``
reads the standard layout (see ``msgs.PEOPLE_POSE_LIST_MSG``) in CDR or ROS 1 straight into
the in-memory PeoplePoseList, with the crops cut from views into the stored bytes. It returns
None for anything it does not recognise, so the caller falls back to the typestore, which
gives the errors.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy.typing as npt

from peoplepose.io.fastimage import ImageHeader, ImageView
from peoplepose.io.msgs import PEOPLE_POSE, PEOPLE_POSE_LIST, Encoding, image_crop
from peoplepose.io.raw import Payload
from peoplepose.io.wire import Cursor, message_cursor
from peoplepose.people import PeoplePose, PeoplePoseList

PEOPLE_LAYOUT_TYPES = (
    PEOPLE_POSE_LIST,
    PEOPLE_POSE,
    "sensor_msgs/msg/Image",
    "std_msgs/msg/Header",
    "builtin_interfaces/msg/Time",
    "geometry_msgs/msg/Pose",
    "geometry_msgs/msg/Point",
    "geometry_msgs/msg/Quaternion",
)
"""The message types whose standard definitions (in ``msgs.typestore``) this reader assumes."""


def parse_pose_list(data: Payload, encoding: Encoding) -> PeoplePoseList | None:
    """The PeoplePoseList in ``data``, or None when it is not the standard layout."""
    cursor = message_cursor(data, encoding)
    if cursor is None:
        return None
    try:
        stamp_ns, frame_id = cursor.header()
        method = cursor.string()
        poses = _poses(cursor, cursor.uint32())
    except (IndexError, ValueError, struct.error):
        return None
    if not cursor.at_end():
        return None
    return PeoplePoseList(method=method, poses=poses, stamp_ns=stamp_ns, frame_id=frame_id)


def _poses(cursor: Cursor, count: int) -> list[PeoplePose]:
    """``count`` PeoplePoses from the cursor on, the cursor moved past them.

    The hot loop of every frame's ground truth (a pose is 17 strings and 3 images), so it
    reads with local state rather than a cursor call per field; the layout is the one
    ``Cursor`` reads: CDR aligns to the field size from ``base`` (ROS 1: ``% 1`` is 0) and
    ends strings with a NUL. IndexError / ValueError / struct.error on bad data.
    """
    data, base, cdr, pos = cursor.data, cursor.base, cursor.cdr, cursor.pos
    end_of_data = len(data)
    word, double, short, nul = (4, 8, 2, 1) if cdr else (1, 1, 1, 0)
    stamp_size = 8 if cdr else 12  # ROS 1 headers start with a uint32 seq
    u32 = cursor.layout("I").unpack_from
    pair = cursor.layout("II").unpack_from
    head = cursor.layout("7d2f")
    offsets = cursor.layout("2h")

    def string() -> str:
        nonlocal pos
        pos += -(pos - base) % word
        start = pos + 4
        end = start + u32(data, pos)[0]
        if end > end_of_data:
            raise IndexError("string runs past the message")
        if cdr and (end == start or data[end - 1] != 0):
            raise ValueError("CDR string without its terminating NUL")
        pos = end
        return str(data[start : end - nul], "utf-8")

    def strings() -> list[str]:
        nonlocal pos
        pos += -(pos - base) % word
        (length,) = u32(data, pos)
        pos += 4
        return [string() for _ in range(length)]

    def crop() -> npt.NDArray[Any] | None:
        nonlocal pos
        pos += -(pos - base) % word + stamp_size
        frame_id = string()
        pos += -(pos - base) % word
        height, width = pair(data, pos)
        pos += 8
        encoding = string()
        is_bigendian = data[pos]
        pos += 1
        pos += -(pos - base) % word
        step, size = pair(data, pos)
        start, pos = pos + 8, pos + 8 + size
        if pos > end_of_data:
            raise IndexError("image data runs past the message")
        if height == 0 or width == 0:
            return None
        view = data[start:pos]
        return image_crop(
            ImageView(ImageHeader(frame_id), height, width, encoding, is_bigendian, step, view)
        )

    poses = []
    for _ in range(count):
        pos += -(pos - base) % word + stamp_size
        string()  # the pose's frame id
        pos += -(pos - base) % double
        x, y, z, qx, qy, qz, qw, confidence, std_dev = head.unpack_from(data, pos)
        pos += head.size
        rgb, depth, user = crop(), crop(), crop()
        pos += -(pos - base) % short
        offset_x, offset_y = offsets.unpack_from(data, pos)
        pos += offsets.size
        names, values = strings(), strings()
        poses.append(
            PeoplePose(
                position=(x, y, z),
                confidence=min(max(confidence, 0.0), 1.0),  # np.clip's result, NaN kept
                std_dev=std_dev,
                orientation=(qx, qy, qz, qw),
                rgb=rgb,
                depth=depth,
                user=user,
                offset_x=offset_x,
                offset_y=offset_y,
                attributes=dict(zip(names, values, strict=False)),
                person_name=string(),
            )
        )
    cursor.pos = pos
    return poses
