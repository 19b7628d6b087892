"""3-D people for Foxglove's 3-D panel: one entity per person on ``/people/<method>/scene``.

Each person is an upright cylinder centred on its position (camera optical frame: the axis
along the camera's up, -y), as tall as its ``height_m`` attribute or ``DEFAULT_HEIGHT_M``, and
``DIAMETER_M`` wide, with a label above it (method, confidence, track id). Every message first
deletes the channel's older entities, so a frame with nobody clears the scene. ROS 2 outputs
get a foxglove_msgs/msg/SceneUpdate, ROS 1 outputs a visualization_msgs/MarkerArray.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from peoplepose.io.messages.definitions import Encoding, make_header
from peoplepose.io.messages.scene import (
    MARKER_ARRAY,
    SCENE_UPDATE,
    scene_schema,
    scene_typestore,
    serialize_scene,
)
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.methods import colour_rgb
from peoplepose.people import PeoplePose, PeoplePoseList

DEFAULT_HEIGHT_M = 1.7
"""The height of a person whose detector measured none: an adult body."""
DIAMETER_M = 0.5
"""The width of every person's cylinder: an adult body's shoulders."""
LABEL_GAP_M = 0.2
LABEL_PX = 14.0
LABEL_M = 0.15
BODY_ALPHA = 0.5
UPRIGHT = (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))
"""The rotation that turns a cylinder's axis (its z) to the camera's up (-y)."""
IDENTITY = (0.0, 0.0, 0.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)
DELETE_ALL = 1  # foxglove_msgs/SceneEntityDeletion.ALL
MARKER_CYLINDER, MARKER_TEXT = 3, 9  # visualization_msgs/Marker types
MARKER_ADD, MARKER_DELETE_ALL = 0, 3

Vector = tuple[float, float, float]
Rgba = tuple[float, float, float, float]
Placement = tuple[Vector, tuple[float, ...]]
"""Where a marker stands and how it is turned (a position and an x, y, z, w quaternion)."""


class Body(NamedTuple):
    """One person as drawn: the entity id, its cylinder, its label and its metadata."""

    entity_id: str
    namespace: str
    marker_id: int
    centre: Vector
    height_m: float
    label_at: Vector
    label: str
    colour: Rgba
    metadata: tuple[tuple[str, str], ...]


def _height(person: PeoplePose) -> tuple[float, str]:
    """The person's measured height and where it came from (``attribute`` or ``default``)."""
    try:
        height = float(person.attributes.get("height_m", "nan"))
    except ValueError:
        height = math.nan
    if math.isfinite(height) and height > 0:
        return height, "attribute"
    return DEFAULT_HEIGHT_M, "default"


def _track(person: PeoplePose) -> int | None:
    """The person's integer track id, if it has one."""
    text = person.attributes.get("track_id")
    try:
        return None if text is None else int(text)
    except ValueError:
        return None


def bodies(people: PeoplePoseList) -> list[Body]:
    """What one frame's scene draws, one ``Body`` per person in list order; a tracked person's
    entity id is its track's (stable over the frames), anyone else's its place in the list."""
    colour: Rgba = (*colour_rgb(people.method), BODY_ALPHA)
    drawn = []
    for index, person in enumerate(people.poses):
        height, source = _height(person)
        track = _track(person)
        kind, number = ("track", track) if track is not None else ("person", index)
        x, y, z = (float(v) for v in person.position)
        label = f"{people.method} {person.confidence:.2f}"
        metadata = [("method", people.method), ("confidence", f"{person.confidence:.3f}")]
        if track is not None:
            label += f" track {track}"
            metadata.append(("track_id", str(track)))
        metadata += [("height_m", f"{height:.2f}"), ("height_from", source)]
        drawn.append(
            Body(
                entity_id=f"{kind}/{number}",
                namespace=f"{people.method}/{kind}",
                marker_id=number,
                centre=(x, y, z),
                height_m=height,
                label_at=(x, y - height / 2 - LABEL_GAP_M, z),
                label=label,
                colour=colour,
                metadata=tuple(metadata),
            )
        )
    return drawn


def _pose(types: dict[str, Any], at: Vector, turn: tuple[float, ...]) -> Any:
    return types["geometry_msgs/msg/Pose"](
        position=types["geometry_msgs/msg/Point"](x=at[0], y=at[1], z=at[2]),
        orientation=types["geometry_msgs/msg/Quaternion"](
            x=turn[0], y=turn[1], z=turn[2], w=turn[3]
        ),
    )


def scene_update_msg(people: PeoplePoseList) -> Any:
    """A foxglove_msgs/msg/SceneUpdate message object for one frame's people."""
    types = scene_typestore(Encoding.CDR).types
    sec, nanosec = divmod(people.stamp_ns, 1_000_000_000)
    time = types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    forever = types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0)
    deletion = types["foxglove_msgs/msg/SceneEntityDeletion"](
        timestamp=time, type=DELETE_ALL, id=""
    )
    colour = types["foxglove_msgs/msg/Color"]
    pair = types["foxglove_msgs/msg/KeyValuePair"]
    entities = []
    for body in bodies(people):
        size = types["geometry_msgs/msg/Vector3"](x=DIAMETER_M, y=DIAMETER_M, z=body.height_m)
        cylinder = types["foxglove_msgs/msg/CylinderPrimitive"](
            pose=_pose(types, body.centre, UPRIGHT),
            size=size,
            bottom_scale=1.0,
            top_scale=1.0,
            color=colour(*body.colour),
        )
        text = types["foxglove_msgs/msg/TextPrimitive"](
            pose=_pose(types, body.label_at, IDENTITY),
            billboard=True,
            font_size=LABEL_PX,
            scale_invariant=True,
            color=colour(*WHITE),
            text=body.label,
        )
        entities.append(
            types["foxglove_msgs/msg/SceneEntity"](
                timestamp=time,
                frame_id=people.frame_id,
                id=body.entity_id,
                lifetime=forever,
                frame_locked=False,
                metadata=[pair(key=k, value=v) for k, v in body.metadata],
                arrows=[],
                cubes=[],
                spheres=[],
                cylinders=[cylinder],
                lines=[],
                triangles=[],
                texts=[text],
                models=[],
            )
        )
    return types[SCENE_UPDATE](deletions=[deletion], entities=entities)


def marker_array_msg(people: PeoplePoseList) -> Any:
    """A ROS 1 visualization_msgs/MarkerArray for one frame's people: a DELETEALL marker, then
    a cylinder (namespace ``<method>/<track|person>``) and a text (``.../text``) per person."""
    store = scene_typestore(Encoding.ROS1)
    types = store.types
    header = make_header(store, people.stamp_ns, people.frame_id)
    forever = types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0)

    def marker(
        namespace: str,
        number: int,
        kind: int,
        action: int,
        placement: Placement,
        scale: Vector,
        rgba: Rgba,
        text: str = "",
    ) -> Any:
        return types["visualization_msgs/msg/Marker"](
            header=header,
            ns=namespace,
            id=number,
            type=kind,
            action=action,
            pose=_pose(types, *placement),
            scale=types["geometry_msgs/msg/Vector3"](x=scale[0], y=scale[1], z=scale[2]),
            color=types["std_msgs/msg/ColorRGBA"](r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]),
            lifetime=forever,
            frame_locked=False,
            points=[],
            colors=[],
            text=text,
            mesh_resource="",
            mesh_use_embedded_materials=False,
        )

    markers = [marker("", 0, 0, MARKER_DELETE_ALL, ((0, 0, 0), IDENTITY), (0, 0, 0), WHITE)]
    for body in bodies(people):
        size = (DIAMETER_M, DIAMETER_M, body.height_m)
        pose = (body.centre, UPRIGHT)
        markers.append(
            marker(
                body.namespace, body.marker_id, MARKER_CYLINDER, MARKER_ADD, pose, size, body.colour
            )
        )
        markers.append(
            marker(
                f"{body.namespace}/text",
                body.marker_id,
                MARKER_TEXT,
                MARKER_ADD,
                (body.label_at, IDENTITY),
                (0.0, 0.0, LABEL_M),
                WHITE,
                body.label,
            )
        )
    return types[MARKER_ARRAY](markers=markers)


def scene_msg(people: PeoplePoseList, encoding: Encoding) -> Any:
    """The scene message object of one frame's people in ``encoding``."""
    return scene_update_msg(people) if encoding is Encoding.CDR else marker_array_msg(people)


def scene_bytes(people: PeoplePoseList, encoding: Encoding) -> bytes:
    """One frame's scene message, serialised."""
    return serialize_scene(scene_msg(people, encoding), encoding)


def scene_channel(writer: AtomicMcapWriter, topic: str) -> int:
    """Register a scene channel of the writer's encoding, with the scene schema."""
    name, schema_encoding, data = scene_schema(writer.encoding)
    return writer.channel(topic, writer.encoding.value, writer.schema(name, schema_encoding, data))
