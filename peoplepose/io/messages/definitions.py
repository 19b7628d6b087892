"""Message definitions (people_msgs, foxglove_msgs), the wire formats, and the typestores.

One typestore per ROS version holds the standard messages plus ours; generic serialisation
goes through rosbags (CDR for ROS 2, ROS 1 wire format), and the full definition text for an
MCAP schema comes from the same store, so a file this package writes is self-describing. The
messages written every frame have codecs of their own (``people``, ``annotations``).
"""

from __future__ import annotations

from enum import StrEnum
from functools import cache
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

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
