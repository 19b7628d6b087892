"""The foxglove_msgs/ImageAnnotations codec: the schema is @foxglove/schemas 2.1.0's to the byte,
the struct writer gives the typestore's bytes in CDR and ROS 1, and mcap's own ROS decoders read
them with the image stamp on the message and on every annotation."""

from __future__ import annotations

import hashlib
import re
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.records import Schema
from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders
from people_strategies import WRITER_PEOPLE, sample_people
from typestore_reference import annotations_msg, outcome

from peoplepose.frame import CameraModel
from peoplepose.io.messages.annotations import no_annotations
from peoplepose.io.messages.definitions import (
    IMAGE_ANNOTATIONS,
    Encoding,
    pinned_definition,
    schema_name,
    schema_text,
    serialize,
)
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.annotations import annotation_shapes, annotations_bytes

CAMERA = CameraModel.kinect_default(320, 240)
# sha256 of generateRosMsgMergedSchema(foxgloveMessageSchemas.ImageAnnotations, {rosVersion})
# from `npm pack @foxglove/schemas@2.1.0` (package sha256 c6d2746e...042fcbf0), run with its
# dependencies installed; the same call gives the pinned SceneUpdate.msg (tests/pipeline).
DEFINITION_SHA256 = {
    Encoding.CDR: "6c7001562a2898d9e76415bd5bb3688f2974ec66d2a9c831b710b35fc9faf754",
    Encoding.ROS1: "5041d1934a1ad20e402801b115b4f77ad4b9fce716758c2b01c6086010e387a8",
}
PARTS = [
    "CircleAnnotation",
    "Point2",
    "Color",
    "KeyValuePair",
    "PointsAnnotation",
    "TextAnnotation",
]
FIELDS = {
    "ImageAnnotations": ["timestamp", "circles", "points", "texts", "metadata"],
    "CircleAnnotation": [
        "timestamp",
        "position",
        "diameter",
        "thickness",
        "fill_color",
        "outline_color",
        "metadata",
    ],
    "Point2": ["x", "y"],
    "Color": ["r", "g", "b", "a"],
    "KeyValuePair": ["key", "value"],
    "PointsAnnotation": [
        "timestamp",
        "type",
        "points",
        "outline_color",
        "outline_colors",
        "fill_color",
        "thickness",
        "metadata",
    ],
    "TextAnnotation": [
        "timestamp",
        "position",
        "text",
        "font_size",
        "text_color",
        "background_color",
        "metadata",
    ],
}
SCHEMA_ENCODING = {Encoding.CDR: "ros2msg", Encoding.ROS1: "ros1msg"}


def field_names(section: str) -> list[str]:
    """The field names of one section of a .msg text (comments and constants left out)."""
    names = []
    for line in section.splitlines():
        words = line.split("#", 1)[0].split()
        if len(words) == 2 and "=" not in words[1] and not line.startswith("MSG:"):
            names.append(words[1])
    return names


@pytest.mark.parametrize("encoding", list(Encoding))
def test_the_schema_is_the_foxglove_schemas_2_1_0_definition(encoding: Encoding) -> None:
    text = pinned_definition(IMAGE_ANNOTATIONS, encoding)
    assert hashlib.sha256(text.encode()).hexdigest() == DEFINITION_SHA256[encoding]
    assert schema_text(IMAGE_ANNOTATIONS, encoding) == text
    name = schema_name(IMAGE_ANNOTATIONS, encoding)
    assert text.startswith(f"# {name}\n")
    parts = re.findall(r"^MSG: foxglove_msgs/(\S+)$", text, flags=re.MULTILINE)
    assert parts == PARTS
    sections = re.split(r"^=+\n", text, flags=re.MULTILINE)
    assert {
        kind: field_names(s) for kind, s in zip(["ImageAnnotations", *parts], sections, strict=True)
    } == (FIELDS)
    time = "builtin_interfaces/Time" if encoding is Encoding.CDR else "time"
    assert re.findall(r"^(\S+) timestamp$", text, flags=re.MULTILINE) == [time] * 4


@settings(max_examples=300, deadline=None)
@given(people=WRITER_PEOPLE, encoding=st.sampled_from(Encoding))
def test_annotations_bytes_equal_the_typestore(people: PeoplePoseList, encoding: Encoding) -> None:
    with np.errstate(all="ignore"):  # projecting infinite or huge positions overflows
        message = annotations_msg(people, CAMERA, encoding)
        expected = outcome(lambda: serialize(message, IMAGE_ANNOTATIONS, encoding))
        assert outcome(lambda: annotations_bytes(people, CAMERA, encoding)) == expected


@pytest.mark.parametrize("encoding", list(Encoding))
def test_annotations_bytes_of_the_sample(encoding: Encoding) -> None:
    people = sample_people()
    message = annotations_msg(people, CAMERA, encoding)
    assert (len(message.points), len(message.circles), len(message.texts)) == (2, 2, 2)
    expected = serialize(message, IMAGE_ANNOTATIONS, encoding)
    assert annotations_bytes(people, CAMERA, encoding) == expected


@pytest.mark.parametrize(
    ("encoding", "annotations"),
    [
        (Encoding.CDR, "00010000 07000000 05000000 00000000 00000000 00000000 00000000"),
        (Encoding.ROS1, "07000000 05000000 00000000 00000000 00000000 00000000"),
    ],
)
def test_an_empty_list_gets_a_stamped_message_with_nothing_to_draw(
    encoding: Encoding, annotations: str
) -> None:
    empty = PeoplePoseList(method="hog", stamp_ns=7_000_000_005, frame_id="cam")
    notes = annotations_bytes(empty, CAMERA, encoding)
    assert notes == bytes.fromhex(annotations)
    assert notes == no_annotations(empty.stamp_ns, encoding)
    assert notes == serialize(annotations_msg(empty, CAMERA, encoding), IMAGE_ANNOTATIONS, encoding)


def mcap_decoder(encoding: Encoding) -> Any:
    """The decoder of the ``mcap_ros2`` or ``mcap_ros1`` package for an annotation channel."""
    schema = Schema(
        id=1,
        name=schema_name(IMAGE_ANNOTATIONS, encoding),
        encoding=SCHEMA_ENCODING[encoding],
        data=schema_text(IMAGE_ANNOTATIONS, encoding).encode(),
    )
    factory = Ros2Decoders() if encoding is Encoding.CDR else Ros1Decoders()
    return factory.decoder_for(encoding.value, schema)


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a decoded time: mcap_ros2's (sec, nanosec) or mcap_ros1's (secs, nsecs)."""
    if hasattr(stamp, "nanosec"):
        return int(stamp.sec) * 10**9 + int(stamp.nanosec)
    return int(stamp.secs) * 10**9 + int(stamp.nsecs)


def rgba(colour: Any) -> tuple[float, float, float, float]:
    return colour.r, colour.g, colour.b, colour.a


@pytest.mark.parametrize("encoding", list(Encoding))
def test_mcap_decoders_read_the_shapes_and_the_image_stamp(encoding: Encoding) -> None:
    people = sample_people()
    shapes = annotation_shapes(people, CAMERA)
    decoded = mcap_decoder(encoding)(annotations_bytes(people, CAMERA, encoding))
    assert stamp_ns(decoded.timestamp) == people.stamp_ns
    assert list(decoded.metadata) == []
    drawn = [*decoded.circles, *decoded.points, *decoded.texts]
    assert len(drawn) == 6
    for annotation in drawn:
        assert stamp_ns(annotation.timestamp) == people.stamp_ns
        assert list(annotation.metadata) == []
    for circle, want in zip(decoded.circles, shapes.circles, strict=True):
        assert (circle.position.x, circle.position.y) == want.position
        assert (circle.diameter, circle.thickness) == (want.diameter, want.thickness)
        assert (rgba(circle.fill_color), rgba(circle.outline_color)) == (
            want.fill_color,
            want.outline_color,
        )
    for box, want_box in zip(decoded.points, shapes.boxes, strict=True):
        assert box.type == want_box.kind == 2  # LINE_LOOP
        assert [(p.x, p.y) for p in box.points] == list(want_box.points)
        assert list(box.outline_colors) == []
        assert rgba(box.outline_color) == want_box.outline_color
        assert (rgba(box.fill_color), box.thickness) == (want_box.fill_color, want_box.thickness)
    for text, want_text in zip(decoded.texts, shapes.texts, strict=True):
        assert (text.text, (text.position.x, text.position.y)) == (
            want_text.text,
            want_text.position,
        )
        assert (text.font_size, rgba(text.text_color), rgba(text.background_color)) == (
            want_text.font_size,
            want_text.text_color,
            want_text.background_color,
        )


@pytest.mark.parametrize("encoding", list(Encoding))
def test_mcap_decoders_read_the_stamp_of_an_empty_frame(encoding: Encoding) -> None:
    empty = PeoplePoseList(method="ppm", stamp_ns=1_700_000_001_000_000_042)
    decoded = mcap_decoder(encoding)(annotations_bytes(empty, CAMERA, encoding))
    assert stamp_ns(decoded.timestamp) == empty.stamp_ns
    assert [list(decoded.circles), list(decoded.points), list(decoded.texts)] == [[], [], []]
    assert list(decoded.metadata) == []
