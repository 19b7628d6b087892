"""The zero-copy Image reader agrees with rosbags' deserialisers and refuses what it cannot read."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from peoplepose.io.messages.definitions import Encoding, typestore
from peoplepose.io.messages.image import parse_image

IMAGE = "sensor_msgs/msg/Image"


def image_bytes(
    encoding: Encoding, frame_id: str, image_encoding: str, data: bytes, big: bool = False
) -> tuple[bytes, object]:
    """A serialised Image and the message it came from."""
    store = typestore(encoding)
    header_type = "std_msgs/msg/Header"
    time = store.types["builtin_interfaces/msg/Time"](sec=7, nanosec=8)
    header_fields = {"stamp": time, "frame_id": frame_id}
    if encoding is Encoding.ROS1:
        header_fields["seq"] = 3
    header = store.types[header_type](**header_fields)
    message = store.types[IMAGE](
        header=header,
        height=2,
        width=max(1, len(data) // 2),
        encoding=image_encoding,
        is_bigendian=int(big),
        step=len(data) // 2,
        data=np.frombuffer(data, np.uint8),
    )
    if encoding is Encoding.CDR:
        raw = store.serialize_cdr(message, IMAGE, little_endian=not big)
    else:
        raw = store.serialize_ros1(message, IMAGE)
    return bytes(raw), message


@settings(max_examples=150, deadline=None)
@given(
    encoding=st.sampled_from(list(Encoding)),
    frame_id=st.text(max_size=9),
    image_encoding=st.sampled_from(["rgb8", "16UC1", "mono8", "32FC1", "bgra8", "x"]),
    data=st.binary(max_size=40),
    big=st.booleans(),
)
def test_parse_image_equals_the_typestore(
    encoding: Encoding, frame_id: str, image_encoding: str, data: bytes, big: bool
) -> None:
    raw, message = image_bytes(encoding, frame_id, image_encoding, data, big)
    parsed = parse_image(raw, encoding)
    assert parsed is not None
    store = typestore(encoding)
    decoded: Any = (
        store.deserialize_cdr(raw, IMAGE)
        if encoding is Encoding.CDR
        else store.deserialize_ros1(raw, IMAGE)
    )
    assert parsed.header.frame_id == decoded.header.frame_id == frame_id
    for name in ("height", "width", "encoding", "is_bigendian", "step"):
        assert getattr(parsed, name) == getattr(decoded, name) == getattr(message, name)
    assert bytes(parsed.data) == decoded.data.tobytes() == data


@pytest.mark.parametrize("encoding", list(Encoding))
def test_parse_image_points_into_the_stored_bytes(encoding: Encoding) -> None:
    raw, _ = image_bytes(encoding, "camera", "mono8", bytes(range(8)))
    parsed = parse_image(raw, encoding)
    assert parsed is not None
    assert parsed.data.obj is raw


@pytest.mark.parametrize("encoding", list(Encoding))
def test_parse_image_refuses_truncated_or_padded_bytes(encoding: Encoding) -> None:
    raw, _ = image_bytes(encoding, "camera", "mono8", bytes(range(8)))
    for cut in range(len(raw)):
        assert parse_image(raw[:cut], encoding) is None
    assert parse_image(raw + bytes(8), encoding) is None
    assert parse_image(b"\x07" + raw[1:], Encoding.CDR) is None
