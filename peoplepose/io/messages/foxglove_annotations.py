"""foxglove.ImageAnnotations in protobuf or JSON, for the image annotations of recordings whose
images are Foxglove SDK messages: the schema each encoding's MCAP channel carries, and the
encoding of one frame's ``Shapes``.

The protobuf schema is the FileDescriptorSet of the current ``@foxglove/schemas`` definition
(top-level ``timestamp`` and ``metadata`` included), built here so nothing is fetched; the
tests prove it equal to the one the ``foxglove-sdk`` package writes. JSON follows Foxglove's
JSON mapping of the same schema: times as ``{sec, nsec}``, enums as numbers.
"""

from __future__ import annotations

import functools
import json
from typing import Any

from google.protobuf import descriptor_pb2, timestamp_pb2

from peoplepose.io.messages import protobuf
from peoplepose.io.messages.annotations import Point, Rgba, Shapes
from peoplepose.io.messages.foxglove import IMAGE_ANNOTATIONS, JSON

JSON_SCHEMA_ENCODING = "jsonschema"
SCHEMA_ENCODING = {protobuf.MESSAGE_ENCODING: protobuf.SCHEMA_ENCODING, JSON: JSON_SCHEMA_ENCODING}
"""The MCAP schema encoding that goes with each message encoding written here."""
POINTS_TYPES = ("UNKNOWN", "POINTS", "LINE_LOOP", "LINE_STRIP", "LINE_LIST")

_F = descriptor_pb2.FieldDescriptorProto
_Type = tuple[int, bool, str]  # protobuf field type, repeated, message or enum type name
_Field = tuple[str, int, int, bool, str]  # name and number, then its _Type


def _message_type(name: str) -> _Type:
    """A field holding one message of type ``name`` (a full name, from the dot)."""
    return (_F.TYPE_MESSAGE, False, name)


def _many(kind: _Type) -> _Type:
    """A repeated field of ``kind``."""
    return (kind[0], True, kind[2])


DOUBLE: _Type = (_F.TYPE_DOUBLE, False, "")
STRING: _Type = (_F.TYPE_STRING, False, "")
TIME = _message_type(".google.protobuf.Timestamp")
COLOR = _message_type(".foxglove.Color")
POINT2 = _message_type(".foxglove.Point2")
KEY_VALUE = _message_type(".foxglove.KeyValuePair")


def _fields(**kinds: _Type) -> tuple[_Field, ...]:
    """A message's fields in their order (the keywords'), numbered from 1."""
    return tuple((name, n, *kind) for n, (name, kind) in enumerate(kinds.items(), 1))


def _annotation(**kinds: _Type) -> tuple[_Field, ...]:
    """An annotation's fields: its ``timestamp``, ``kinds``, then its ``metadata``."""
    return _fields(timestamp=TIME, **kinds, metadata=_many(KEY_VALUE))


# message -> its fields: (name, number, type, repeated, message or enum type name)
_MESSAGES: dict[str, tuple[_Field, ...]] = {
    "Color": _fields(r=DOUBLE, g=DOUBLE, b=DOUBLE, a=DOUBLE),
    "KeyValuePair": _fields(key=STRING, value=STRING),
    "Point2": _fields(x=DOUBLE, y=DOUBLE),
    "CircleAnnotation": _annotation(
        position=POINT2, diameter=DOUBLE, thickness=DOUBLE, fill_color=COLOR, outline_color=COLOR
    ),
    "PointsAnnotation": _annotation(
        type=(_F.TYPE_ENUM, False, ".foxglove.PointsAnnotation.Type"),
        points=_many(POINT2),
        outline_color=COLOR,
        outline_colors=_many(COLOR),
        fill_color=COLOR,
        thickness=DOUBLE,
    ),
    "TextAnnotation": _annotation(
        position=POINT2, text=STRING, font_size=DOUBLE, text_color=COLOR, background_color=COLOR
    ),
    "ImageAnnotations": (  # numbered as in the .proto, not in order
        ("timestamp", 5, *TIME),
        ("circles", 1, *_many(_message_type(".foxglove.CircleAnnotation"))),
        ("points", 2, *_many(_message_type(".foxglove.PointsAnnotation"))),
        ("texts", 3, *_many(_message_type(".foxglove.TextAnnotation"))),
        ("metadata", 4, *_many(KEY_VALUE)),
    ),
}


def _message(name: str) -> descriptor_pb2.DescriptorProto:
    message = descriptor_pb2.DescriptorProto(name=name)
    for field_name, number, kind, repeated, type_name in _MESSAGES[name]:
        label = _F.LABEL_REPEATED if repeated else _F.LABEL_OPTIONAL
        field = message.field.add(name=field_name, number=number, type=kind, label=label)
        if type_name:
            field.type_name = type_name
    if name == "PointsAnnotation":
        kinds = message.enum_type.add(name="Type")
        for number, value in enumerate(POINTS_TYPES):
            kinds.value.add(name=value, number=number)
    if name == "ImageAnnotations":  # `optional` in the .proto: a synthetic oneof
        message.oneof_decl.add(name="_timestamp")
        message.field[0].oneof_index = 0
        message.field[0].proto3_optional = True
    return message


@functools.cache
def descriptor_set() -> bytes:
    """The serialised FileDescriptorSet of foxglove.ImageAnnotations (the protobuf schema)."""
    timestamp = descriptor_pb2.FileDescriptorProto()
    timestamp_pb2.DESCRIPTOR.CopyToProto(timestamp)
    foxglove = descriptor_pb2.FileDescriptorProto(
        name="foxglove/ImageAnnotations.proto",
        package="foxglove",
        syntax="proto3",
        dependency=[timestamp.name],
        message_type=[_message(name) for name in _MESSAGES],
    )
    files = descriptor_pb2.FileDescriptorSet(file=[timestamp, foxglove])
    data: bytes = files.SerializeToString(deterministic=True)
    return data


def _json_type(kind: int, type_name: str) -> dict[str, Any]:
    if kind == _F.TYPE_MESSAGE:
        return _json_object(type_name.rsplit(".", 1)[-1])
    if kind == _F.TYPE_ENUM:
        return {"type": "integer", "enum": list(range(len(POINTS_TYPES)))}
    return {"type": "string"} if kind == _F.TYPE_STRING else {"type": "number"}


def _json_object(name: str) -> dict[str, Any]:
    if name == "Timestamp":
        bounds = {"sec": {"minimum": 0}, "nsec": {"minimum": 0, "maximum": 999_999_999}}
        properties = {key: {"type": "integer", **bound} for key, bound in bounds.items()}
        return {"title": "time", "type": "object", "properties": properties}
    fields = {}
    for field_name, _, kind, repeated, type_name in _MESSAGES[name]:
        item = _json_type(kind, type_name)
        fields[field_name] = {"type": "array", "items": item} if repeated else item
    return {"title": f"foxglove.{name}", "type": "object", "properties": fields}


@functools.cache
def json_schema() -> bytes:
    """The JSON Schema of foxglove.ImageAnnotations in Foxglove's JSON mapping, nothing shared
    by reference (``$ref``), as the schemas of ``@foxglove/schemas`` are written."""
    return json.dumps(_json_object("ImageAnnotations"), separators=(",", ":")).encode()


def schema(message_encoding: str) -> tuple[str, str, bytes]:
    """Name, encoding and data of the MCAP schema for ImageAnnotations in ``message_encoding``."""
    data = descriptor_set() if message_encoding == protobuf.MESSAGE_ENCODING else json_schema()
    return IMAGE_ANNOTATIONS, SCHEMA_ENCODING[message_encoding], data


def _point(point: Point) -> dict[str, float]:
    return {"x": point[0], "y": point[1]}


def _colour(rgba: Rgba) -> dict[str, float]:
    return dict(zip("rgba", rgba, strict=True))


def annotation_fields(shapes: Shapes, time: dict[str, int]) -> dict[str, Any]:
    """One frame's ImageAnnotations as plain fields, every part and the whole stamped ``time``
    (``{sec, nsec}`` in JSON, ``{seconds, nanos}`` for a google.protobuf.Timestamp)."""
    circles = [
        {
            "timestamp": time,
            "position": _point(c.position),
            "diameter": c.diameter,
            "thickness": c.thickness,
            "fill_color": _colour(c.fill_color),
            "outline_color": _colour(c.outline_color),
        }
        for c in shapes.circles
    ]
    points = [
        {
            "timestamp": time,
            "type": b.kind,
            "points": [_point(p) for p in b.points],
            "outline_color": _colour(b.outline_color),
            "fill_color": _colour(b.fill_color),
            "thickness": b.thickness,
        }
        for b in shapes.boxes
    ]
    texts = [
        {
            "timestamp": time,
            "position": _point(t.position),
            "text": t.text,
            "font_size": t.font_size,
            "text_color": _colour(t.text_color),
            "background_color": _colour(t.background_color),
        }
        for t in shapes.texts
    ]
    return {"timestamp": time, "circles": circles, "points": points, "texts": texts}


def serialize_image_annotations(shapes: Shapes, stamp_ns: int, message_encoding: str) -> bytes:
    """One frame's foxglove.ImageAnnotations in ``message_encoding`` (protobuf or json)."""
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    if message_encoding == JSON:
        fields = annotation_fields(shapes, {"sec": sec, "nsec": nsec})
        return json.dumps(fields, separators=(",", ":")).encode()
    fields = annotation_fields(shapes, {"seconds": sec, "nanos": nsec})
    cls = protobuf.message_class(IMAGE_ANNOTATIONS, descriptor_set())
    data: bytes = cls(**fields).SerializeToString(deterministic=True)
    return data
