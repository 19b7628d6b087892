"""Message definitions of the 3-D people channels: foxglove_msgs/msg/SceneUpdate (ROS 2) and
visualization_msgs/MarkerArray (ROS 1).

``SceneUpdate.msg`` beside this module is the definition of foxglove_msgs/msg/SceneUpdate with
every type it depends on, as the npm package ``@foxglove/schemas`` 2.1.0 generates it
(``generateRosMsgMergedSchema(foxgloveMessageSchemas.SceneUpdate, {rosVersion: 2})``, the
concatenated ``MSG:`` sections that ``mcap_ros2`` reads), kept byte for byte: it is the schema
of every ROS 2 scene channel. MarkerArray is a standard ROS 1 message of rosbags' typestore.
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from peoplepose.io.messages.definitions import Encoding, schema_name, schema_text, typestore

SCENE_UPDATE = "foxglove_msgs/msg/SceneUpdate"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
FOXGLOVE_SCHEMAS_VERSION = "2.1.0"

SCENE_TYPE = {Encoding.CDR: SCENE_UPDATE, Encoding.ROS1: MARKER_ARRAY}
SCHEMA_ENCODING = {Encoding.CDR: "ros2msg", Encoding.ROS1: "ros1msg"}


@cache
def scene_update_definition() -> str:
    """The concatenated ROS 2 definition of foxglove_msgs/msg/SceneUpdate from
    ``@foxglove/schemas``."""
    return files("peoplepose.io.messages").joinpath("SceneUpdate.msg").read_text(encoding="utf-8")


@cache
def scene_typestore(encoding: Encoding) -> Typestore:
    """A typestore that knows the scene message of ``encoding``: ROS 2 Humble plus the
    foxglove_msgs types of ``SceneUpdate.msg``, or the package's ROS 1 store."""
    if encoding is Encoding.ROS1:
        return typestore(encoding)
    store = get_typestore(Stores.ROS2_HUMBLE)
    parsed = get_types_from_msg(scene_update_definition(), SCENE_UPDATE)
    store.register({name: t for name, t in parsed.items() if name.startswith("foxglove_msgs/")})
    return store


def scene_schema(encoding: Encoding) -> tuple[str, str, bytes]:
    """The MCAP schema (name, encoding, data) of a scene channel in ``encoding``."""
    typename = SCENE_TYPE[encoding]
    if encoding is Encoding.CDR:
        text = scene_update_definition()
    else:
        text = schema_text(typename, encoding)
    return schema_name(typename, encoding), SCHEMA_ENCODING[encoding], text.encode()


def serialize_scene(message: object, encoding: Encoding) -> bytes:
    """Serialise a scene message object of ``scene_typestore(encoding)``."""
    store = scene_typestore(encoding)
    if encoding is Encoding.ROS1:
        return bytes(store.serialize_ros1(message, MARKER_ARRAY))
    return bytes(store.serialize_cdr(message, SCENE_UPDATE))


def deserialize_scene(data: bytes | memoryview, encoding: Encoding) -> Any:
    """Decode a serialised scene message into a rosbags message object."""
    store = scene_typestore(encoding)
    if encoding is Encoding.ROS1:
        return store.deserialize_ros1(data, MARKER_ARRAY)
    return store.deserialize_cdr(data, SCENE_UPDATE)
