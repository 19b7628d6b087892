"""Message definitions (people_msgs, foxglove_msgs) and conversion to and from PeoplePose.

One typestore per ROS version holds the standard messages plus ours; serialisation goes
through rosbags (CDR for ROS 2, ROS 1 wire format), and the full definition text for an
MCAP schema comes from the same store, so a file this package writes is self-describing.
"""

from __future__ import annotations

from enum import StrEnum
from functools import cache
from typing import Any

import numpy as np
import numpy.typing as npt
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from peoplepose.people import PeoplePose, PeoplePoseList

PEOPLE_POSE = "people_msgs/msg/PeoplePose"
PEOPLE_POSE_LIST = "people_msgs/msg/PeoplePoseList"
IMAGE_ANNOTATIONS = "foxglove_msgs/msg/ImageAnnotations"

PEOPLE_POSE_MSG = """\
string NO_RECOGNITION_MADE=NOREC
string RECOGNITION_FAILED=RECFAIL
std_msgs/Header header
geometry_msgs/Pose pose
float32 confidence
float32 std_dev
sensor_msgs/Image rgb
sensor_msgs/Image depth
sensor_msgs/Image user
int16 images_offsetx
int16 images_offsety
string[] attributes_names
string[] attributes_values
string person_name
"""

PEOPLE_POSE_LIST_MSG = """\
std_msgs/Header header
string method
people_msgs/PeoplePose[] poses
"""

FOXGLOVE_MSGS = {
    "foxglove_msgs/msg/Point2": "float64 x\nfloat64 y\n",
    "foxglove_msgs/msg/Color": "float64 r\nfloat64 g\nfloat64 b\nfloat64 a\n",
    "foxglove_msgs/msg/CircleAnnotation": """\
builtin_interfaces/Time timestamp
foxglove_msgs/Point2 position
float64 diameter
float64 thickness
foxglove_msgs/Color fill_color
foxglove_msgs/Color outline_color
""",
    "foxglove_msgs/msg/PointsAnnotation": """\
uint8 UNKNOWN=0
uint8 POINTS=1
uint8 LINE_LOOP=2
uint8 LINE_STRIP=3
uint8 LINE_LIST=4
builtin_interfaces/Time timestamp
uint8 type
foxglove_msgs/Point2[] points
foxglove_msgs/Color outline_color
foxglove_msgs/Color[] outline_colors
foxglove_msgs/Color fill_color
float64 thickness
""",
    "foxglove_msgs/msg/TextAnnotation": """\
builtin_interfaces/Time timestamp
foxglove_msgs/Point2 position
string text
float64 font_size
foxglove_msgs/Color text_color
foxglove_msgs/Color background_color
""",
    IMAGE_ANNOTATIONS: """\
foxglove_msgs/CircleAnnotation[] circles
foxglove_msgs/PointsAnnotation[] points
foxglove_msgs/TextAnnotation[] texts
""",
}


class Encoding(StrEnum):
    """Wire formats: ROS 2 CDR and ROS 1 serialisation."""

    CDR = "cdr"
    ROS1 = "ros1"


@cache
def typestore(encoding: Encoding) -> Typestore:
    """The typestore for one wire format, with people_msgs and foxglove_msgs registered."""
    store = get_typestore(Stores.ROS1_NOETIC if encoding is Encoding.ROS1 else Stores.ROS2_HUMBLE)
    types: dict[str, Any] = {}
    types.update(get_types_from_msg(PEOPLE_POSE_MSG, PEOPLE_POSE))
    types.update(get_types_from_msg(PEOPLE_POSE_LIST_MSG, PEOPLE_POSE_LIST))
    for name, text in FOXGLOVE_MSGS.items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


def schema_name(typename: str, encoding: Encoding) -> str:
    """The schema name as written in an MCAP: ``pkg/msg/T`` for ROS 2, ``pkg/T`` for ROS 1."""
    return typename if encoding is Encoding.CDR else typename.replace("/msg/", "/")


@cache
def schema_text(typename: str, encoding: Encoding) -> str:
    """The full message definition (with its dependencies) for an MCAP schema record; made
    once per type and wire format (rosbags takes about 1 ms to generate one)."""
    version = 1 if encoding is Encoding.ROS1 else 2
    return typestore(encoding).generate_msgdef(typename, ros_version=version)[0]


def serialize(message: object, typename: str, encoding: Encoding) -> bytes:
    """Serialise a rosbags message object."""
    store = typestore(encoding)
    if encoding is Encoding.ROS1:
        return bytes(store.serialize_ros1(message, typename))
    return bytes(store.serialize_cdr(message, typename))


def deserialize(data: bytes | memoryview, typename: str, encoding: Encoding) -> Any:
    """Deserialise bytes into a rosbags message object."""
    store = typestore(encoding)
    if encoding is Encoding.ROS1:
        return store.deserialize_ros1(data, typename)
    return store.deserialize_cdr(data, typename)


def make_header(store: Typestore, stamp_ns: int, frame_id: str) -> Any:
    """A std_msgs/Header of ``store`` (with seq 0 where the type has one)."""
    stamp = store.types["builtin_interfaces/msg/Time"](
        sec=int(stamp_ns // 1_000_000_000), nanosec=int(stamp_ns % 1_000_000_000)
    )
    header_type = store.types["std_msgs/msg/Header"]
    if "seq" in getattr(header_type, "__dataclass_fields__", {}):
        return header_type(seq=0, stamp=stamp, frame_id=frame_id)
    return header_type(stamp=stamp, frame_id=frame_id)


def stamp_of(header: Any) -> int:
    """Nanoseconds since the epoch from a message header."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def clip_int16(value: int) -> int:
    """A crop offset as the int16 ``images_offsetx`` / ``images_offsety`` field holds it."""
    return int(min(max(value, -32768), 32767))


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


def _image(store: Typestore, array: npt.NDArray[Any] | None, header: Any) -> Any:
    image_type = store.types["sensor_msgs/msg/Image"]
    if array is None:
        empty = np.zeros(0, np.uint8)
        return image_type(
            header=header, height=0, width=0, encoding="", is_bigendian=0, step=0, data=empty
        )
    encoding, step, array = crop_pixels(array)
    height, width = array.shape[:2]
    return image_type(
        header=header,
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=0,
        step=step,
        data=array.reshape(-1).view(np.uint8),
    )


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


def pose_list_to_msg(people: PeoplePoseList, encoding: Encoding) -> Any:
    """A PeoplePoseList as a rosbags message object of the given wire format."""
    store = typestore(encoding)
    header = make_header(store, people.stamp_ns, people.frame_id)
    pose_type = store.types["geometry_msgs/msg/Pose"]
    point_type = store.types["geometry_msgs/msg/Point"]
    quat_type = store.types["geometry_msgs/msg/Quaternion"]
    person_type = store.types[PEOPLE_POSE]
    poses = []
    for person in people.poses:
        qx, qy, qz, qw = person.orientation
        poses.append(
            person_type(
                header=header,
                pose=pose_type(
                    position=point_type(*person.position),
                    orientation=quat_type(x=qx, y=qy, z=qz, w=qw),
                ),
                confidence=float(person.confidence),
                std_dev=float(person.std_dev),
                rgb=_image(store, person.rgb, header),
                depth=_image(store, person.depth, header),
                user=_image(store, person.user, header),
                images_offsetx=clip_int16(person.offset_x),
                images_offsety=clip_int16(person.offset_y),
                attributes_names=list(person.attributes.keys()),
                attributes_values=list(person.attributes.values()),
                person_name=person.person_name,
            )
        )
    return store.types[PEOPLE_POSE_LIST](header=header, method=people.method, poses=poses)


def pose_list_from_msg(message: Any) -> PeoplePoseList:
    """A rosbags PeoplePoseList message object back to the in-memory type."""
    poses = []
    for person in message.poses:
        position = person.pose.position
        orientation = person.pose.orientation
        poses.append(
            PeoplePose(
                position=(position.x, position.y, position.z),
                confidence=float(np.clip(person.confidence, 0.0, 1.0)),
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


def serialize_pose_list(people: PeoplePoseList, encoding: Encoding) -> bytes:
    """Serialise a PeoplePoseList for a ``/people/<method>`` channel."""
    return serialize(pose_list_to_msg(people, encoding), PEOPLE_POSE_LIST, encoding)


def deserialize_pose_list(data: bytes | memoryview, encoding: Encoding) -> PeoplePoseList:
    """Decode a serialised PeoplePoseList."""
    return pose_list_from_msg(deserialize(data, PEOPLE_POSE_LIST, encoding))
