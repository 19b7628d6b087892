"""Message definitions (people_msgs, foxglove_msgs), the wire formats, and the typestores.

One typestore per ROS version holds the standard messages plus ours; generic serialisation
goes through rosbags (CDR for ROS 2, ROS 1 wire format), and the full definition text for an
MCAP schema comes from the same store, so a file this package writes is self-describing. The
messages written every frame have codecs of their own (``people``, ``annotations``).

``ImageAnnotations.msg`` and ``ImageAnnotations.ros1.msg`` beside this module are the
definitions of foxglove_msgs/msg/ImageAnnotations with every type it depends on, as the npm
package ``@foxglove/schemas`` 2.1.0 generates them
(``generateRosMsgMergedSchema(foxgloveMessageSchemas.ImageAnnotations, {rosVersion: 2})``,
and ``rosVersion: 1``), kept byte for byte: they define the foxglove_msgs types of both
typestores and are the schemas of the annotation channels.
"""

from __future__ import annotations

from enum import StrEnum
from functools import cache
from importlib.resources import files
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


class Encoding(StrEnum):
    """Wire formats: ROS 2 CDR and ROS 1 serialisation."""

    CDR = "cdr"
    ROS1 = "ros1"


PINNED_FILES = {
    IMAGE_ANNOTATIONS: {
        Encoding.CDR: "ImageAnnotations.msg",
        Encoding.ROS1: "ImageAnnotations.ros1.msg",
    },
}
"""Per type, the package files that hold its ``@foxglove/schemas`` definition per wire format."""


@cache
def pinned_definition(typename: str, encoding: Encoding) -> str:
    """The ``@foxglove/schemas`` definition of ``typename`` in ``encoding``, as kept in the
    package (a KeyError for a type without one)."""
    name = PINNED_FILES[typename][encoding]
    return files("peoplepose.io.messages").joinpath(name).read_text(encoding="utf-8")


@cache
def typestore(encoding: Encoding) -> Typestore:
    """The typestore for one wire format, with people_msgs and foxglove_msgs registered."""
    store = get_typestore(Stores.ROS1_NOETIC if encoding is Encoding.ROS1 else Stores.ROS2_HUMBLE)
    types: dict[str, Any] = {}
    types.update(get_types_from_msg(PEOPLE_POSE_MSG, PEOPLE_POSE))
    types.update(get_types_from_msg(PEOPLE_POSE_LIST_MSG, PEOPLE_POSE_LIST))
    for typename in PINNED_FILES:
        types.update(get_types_from_msg(pinned_definition(typename, encoding), typename))
    store.register(types)
    return store


def schema_name(typename: str, encoding: Encoding) -> str:
    """The schema name as written in an MCAP: ``pkg/msg/T`` for ROS 2, ``pkg/T`` for ROS 1."""
    return typename if encoding is Encoding.CDR else typename.replace("/msg/", "/")


@cache
def schema_text(typename: str, encoding: Encoding) -> str:
    """The full message definition (with its dependencies) for an MCAP schema record: the
    pinned ``@foxglove/schemas`` text where there is one, else the typestore's; made once per
    type and wire format (rosbags takes about 1 ms to generate one)."""
    if typename in PINNED_FILES:
        return pinned_definition(typename, encoding)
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
