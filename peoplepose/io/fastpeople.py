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

from peoplepose.io.fastimage import read_image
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
        poses = [_pose(cursor) for _ in range(cursor.uint32())]
    except (IndexError, ValueError, struct.error):
        return None
    if not cursor.at_end():
        return None
    return PeoplePoseList(method=method, poses=poses, stamp_ns=stamp_ns, frame_id=frame_id)


def _pose(cursor: Cursor) -> PeoplePose:
    """One PeoplePose; ValueError when it refuses its values."""
    cursor.header()
    x, y, z, qx, qy, qz, qw, confidence, std_dev = cursor.fields("7d2f", 8)
    rgb, depth, user = read_image(cursor), read_image(cursor), read_image(cursor)
    offset_x, offset_y = cursor.fields("2h", 2)
    names, values = cursor.strings(), cursor.strings()
    person_name = cursor.string()
    return PeoplePose(
        position=(x, y, z),
        confidence=min(max(confidence, 0.0), 1.0),  # np.clip's result, NaN kept
        std_dev=std_dev,
        orientation=(qx, qy, qz, qw),
        rgb=image_crop(rgb),
        depth=image_crop(depth),
        user=image_crop(user),
        offset_x=offset_x,
        offset_y=offset_y,
        attributes=dict(zip(names, values, strict=False)),
        person_name=person_name,
    )
