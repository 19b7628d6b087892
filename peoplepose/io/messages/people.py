"""people_msgs/PeoplePoseList: one codec, straight between the bytes and PeoplePoseList.

Every frame writes a list per detector and reads the ground truth's; building rosbags message
objects costs tens of microseconds a message and copies every crop. ``serialize_pose_list``
writes the standard layout (``definitions.PEOPLE_POSE_LIST_MSG``) in little-endian CDR or
ROS 1 with ``cdr.Writer``; ``parse_pose_list`` reads it with ``cdr.Cursor``, the crops cut
from views into the stored bytes, and returns None for any other layout. A list whose type
is defined otherwise (another file's schema) is read through the typestore, and
``pose_list_from_msg`` turns that message object into the in-memory type. The tests prove the
bytes equal to the typestore's serialisation.
"""

from __future__ import annotations

import struct
from typing import Any

from peoplepose.io.messages.cdr import Cursor, Writer, message_cursor
from peoplepose.io.messages.definitions import (
    PEOPLE_POSE,
    PEOPLE_POSE_LIST,
    Encoding,
    deserialize,
    stamp_of,
)
from peoplepose.io.messages.image import empty_image, image_crop, read_image, write_image
from peoplepose.io.stored import Payload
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
"""The message types whose standard definitions (in ``definitions.typestore``) the codec
assumes."""


def clip_int16(value: int) -> int:
    """A crop offset as the int16 ``images_offsetx`` / ``images_offsety`` field holds it."""
    return int(min(max(value, -32768), 32767))


def _write_pose(writer: Writer, person: PeoplePose, header: bytes, empty: bytes) -> None:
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
            write_image(writer, crop, header)
    writer.fields("2h", 2, clip_int16(person.offset_x), clip_int16(person.offset_y))
    writer.strings(list(person.attributes.keys()))
    writer.strings(list(person.attributes.values()))
    writer.string(person.person_name)


def serialize_pose_list(people: PeoplePoseList, encoding: Encoding) -> bytes:
    """A PeoplePoseList for a ``/people/<method>`` channel, serialised in ``encoding``."""
    writer = Writer(encoding)
    header = writer.header(people.stamp_ns, people.frame_id)
    writer.string(people.method)
    writer.uint32(len(people.poses))
    empty = empty_image(encoding, header) if people.poses else b""
    for person in people.poses:
        _write_pose(writer, person, header, empty)
    return writer.finish()


def parse_pose_list(data: Payload, encoding: Encoding) -> PeoplePoseList | None:
    """The PeoplePoseList in ``data``, or None when it is not the standard layout."""
    cursor = message_cursor(data, encoding)
    if cursor is None:
        return None
    try:
        stamp_ns, frame_id = cursor.header()
        method = cursor.string()
        poses = [_read_pose(cursor) for _ in range(cursor.uint32())]
    except (IndexError, ValueError, struct.error):
        return None
    if not cursor.at_end():
        return None
    return PeoplePoseList(method=method, poses=poses, stamp_ns=stamp_ns, frame_id=frame_id)


def _read_pose(cursor: Cursor) -> PeoplePose:
    """One PeoplePose from the cursor on; IndexError / ValueError / struct.error on bad data."""
    cursor.header()  # the pose's own header: the list's
    x, y, z, qx, qy, qz, qw, confidence, std_dev = cursor.fields("7d2f", 8)
    rgb, depth, user = (image_crop(read_image(cursor)) for _ in range(3))
    offset_x, offset_y = cursor.fields("2h", 2)
    names, values = cursor.strings(), cursor.strings()
    return PeoplePose(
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
        person_name=cursor.string(),
    )


def pose_list_from_msg(message: Any) -> PeoplePoseList:
    """A PeoplePoseList message object of the typestore (a list of another layout) back to
    the in-memory type."""
    poses = []
    for person in message.poses:
        position = person.pose.position
        orientation = person.pose.orientation
        poses.append(
            PeoplePose(
                position=(position.x, position.y, position.z),
                confidence=min(max(float(person.confidence), 0.0), 1.0),
                std_dev=float(person.std_dev),
                orientation=(orientation.x, orientation.y, orientation.z, orientation.w),
                rgb=image_crop(person.rgb),
                depth=image_crop(person.depth),
                user=image_crop(person.user),
                offset_x=int(person.images_offsetx),
                offset_y=int(person.images_offsety),
                attributes=dict(
                    zip(person.attributes_names, person.attributes_values, strict=False)
                ),
                person_name=person.person_name,
            )
        )
    return PeoplePoseList(
        method=message.method,
        poses=poses,
        stamp_ns=stamp_of(message.header),
        frame_id=message.header.frame_id,
    )


def deserialize_pose_list(data: Payload, encoding: Encoding) -> PeoplePoseList:
    """Decode a serialised PeoplePoseList of the standard layout (read in place), else
    through the typestore, whose SerdeError then says what is wrong."""
    parsed = parse_pose_list(data, encoding)
    if parsed is not None:
        return parsed
    return pose_list_from_msg(deserialize(bytes(data), PEOPLE_POSE_LIST, encoding))
