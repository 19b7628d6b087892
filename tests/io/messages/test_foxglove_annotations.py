"""foxglove.ImageAnnotations: the protobuf schema built here is the one ``foxglove-sdk`` ships,
and a frame's shapes encode alike in protobuf and JSON, each part stamped with the frame."""

from __future__ import annotations

import json
from typing import Any

import foxglove.messages
from google.protobuf import descriptor_pb2
from google.protobuf.json_format import MessageToDict
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

from peoplepose.io.messages.annotations import LINE_LOOP, Box, Circle, Shapes, Text
from peoplepose.io.messages.foxglove_annotations import (
    descriptor_set,
    json_schema,
    schema,
    serialize_image_annotations,
)

STAMP_NS = 1_700_000_012_345_678_901
STAMP_TEXT = "2023-11-14T22:13:32.345678901Z"  # how protobuf's JSON shows that Timestamp
SHAPES = Shapes(
    0,
    0,
    [Circle((10.5, 20.25), 12.0, 3.0, (1.0, 0.5, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0))],
    [
        Box(
            LINE_LOOP,
            ((1.0, 2.0), (9.0, 2.0), (9.0, 30.0), (1.0, 30.0)),
            (0.0, 1.0, 0.0, 1.0),
            (0.0, 0.0, 0.0, 0.0),
            2.0,
        )
    ],
    [Text((1.0, 0.0), "ppm 0.75", 14.0, (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.0, 0.6))],
)


def _messages(data: bytes) -> dict[str, Any]:
    """Every message and enum of a FileDescriptorSet by full name, as comparable fields."""
    found: dict[str, Any] = {}
    for file in descriptor_pb2.FileDescriptorSet.FromString(data).file:
        for message in file.message_type:
            fields = sorted(
                (f.name, f.number, f.label, f.type, f.type_name, f.proto3_optional)
                for f in message.field
            )
            found[f"{file.package}.{message.name}"] = fields
            for enum in message.enum_type:
                values = [(v.name, v.number) for v in enum.value]
                found[f"{file.package}.{message.name}.{enum.name}"] = values
    return found


def test_the_descriptor_set_is_the_foxglove_sdks() -> None:
    sdk = foxglove.messages.ImageAnnotations.get_schema()
    assert _messages(descriptor_set()) == _messages(sdk.data)
    assert "foxglove.ImageAnnotations" in _messages(sdk.data)
    assert schema("protobuf") == ("foxglove.ImageAnnotations", "protobuf", descriptor_set())
    assert schema("json") == ("foxglove.ImageAnnotations", "jsonschema", json_schema())


def _decoded_as_sdk(data: bytes) -> dict[str, Any]:
    sdk = foxglove.messages.ImageAnnotations.get_schema()
    decode = DecoderFactory().decoder_for(
        "protobuf", Schema(id=1, name=sdk.name, encoding=sdk.encoding, data=sdk.data)
    )
    assert decode is not None
    fields: dict[str, Any] = MessageToDict(decode(data), preserving_proto_field_name=True)
    return fields


def test_protobuf_and_json_encode_the_same_annotations_stamped_with_the_frame() -> None:
    proto = _decoded_as_sdk(serialize_image_annotations(SHAPES, STAMP_NS, "protobuf"))
    from_json = json.loads(serialize_image_annotations(SHAPES, STAMP_NS, "json"))
    assert proto["timestamp"] == STAMP_TEXT
    assert from_json["timestamp"] == {"sec": 1700000012, "nsec": 345678901}
    for kind in ("circles", "points", "texts"):
        assert len(proto[kind]) == len(from_json[kind]) == 1
        assert proto[kind][0]["timestamp"] == proto["timestamp"]
        assert from_json[kind][0]["timestamp"] == from_json["timestamp"]
    assert proto["points"][0]["type"] == "LINE_LOOP" and from_json["points"][0]["type"] == 2
    assert [p["y"] for p in from_json["points"][0]["points"]] == [2.0, 2.0, 30.0, 30.0]
    assert proto["points"][0]["points"][3] == {"x": 1.0, "y": 30.0}
    assert proto["circles"][0]["position"] == from_json["circles"][0]["position"]
    assert proto["texts"][0]["text"] == from_json["texts"][0]["text"] == "ppm 0.75"
    assert from_json["texts"][0]["background_color"] == {"r": 0, "g": 0, "b": 0, "a": 0.6}


def test_a_frame_without_people_still_carries_its_stamp() -> None:
    empty = Shapes(0, 0, [], [], [])
    proto = _decoded_as_sdk(serialize_image_annotations(empty, STAMP_NS, "protobuf"))
    assert proto == {"timestamp": STAMP_TEXT}
    from_json = json.loads(serialize_image_annotations(empty, STAMP_NS, "json"))
    assert from_json["timestamp"] == {"sec": 1700000012, "nsec": 345678901}
    assert from_json["circles"] == from_json["points"] == from_json["texts"] == []


def _undeclared(value: Any, node: dict[str, Any], where: str) -> list[str]:
    """Where ``value`` has a field or type that the JSON schema ``node`` does not declare."""
    kind = node.get("type")
    if kind == "object":
        if not isinstance(value, dict):
            return [where]
        props = node["properties"]
        missing = [f"{where}.{key}" for key in value if key not in props]
        return missing + [
            bad
            for key, item in value.items()
            if key in props
            for bad in _undeclared(item, props[key], f"{where}.{key}")
        ]
    if kind == "array":
        if not isinstance(value, list):
            return [where]
        items = node["items"]
        return [
            b for i, item in enumerate(value) for b in _undeclared(item, items, f"{where}[{i}]")
        ]
    expected = {"number": (int, float), "integer": (int,), "string": (str,)}[kind]
    return [] if isinstance(value, expected) else [where]


def test_json_annotations_fit_the_json_schema_the_channel_carries() -> None:
    node = json.loads(json_schema())
    assert node["title"] == "foxglove.ImageAnnotations" and "$ref" not in json_schema().decode()
    assert set(node["properties"]) == {"timestamp", "circles", "points", "texts", "metadata"}
    message = json.loads(serialize_image_annotations(SHAPES, STAMP_NS, "json"))
    assert _undeclared(message, node, "") == []
    assert _undeclared({"labels": []}, node, "") == [".labels"]  # the check can fail
