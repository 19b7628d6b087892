"""The TFMessage codec: the typestore's bytes read, its bytes written, bad messages refused."""

from __future__ import annotations

import pytest
import tfmaker
from rosbags.typesys import Stores, get_typestore

from peoplepose.io.messages.cdr import Writer
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.tf import Transform, parse_tf, serialize_tf

TRANSFORMS = [
    Transform(
        "base_footprint", "camera_link", 5 * 10**9 + 7, (0.1, -0.2, 1.3), (0.0, 0.6, 0.0, 0.8)
    ),
    Transform(
        "camera_link", "camera_optical", 5 * 10**9 + 7, (0.0, 0.0, 0.0), (-0.5, 0.5, -0.5, 0.5)
    ),
]
STORES = {Encoding.CDR: get_typestore(Stores.ROS2_HUMBLE), Encoding.ROS1: tfmaker.ros1_store()}


def _typestore_bytes(encoding: Encoding, transforms: list[Transform], typename: str) -> bytes:
    store = STORES[encoding]
    ros1 = encoding is Encoding.ROS1
    _, found = tfmaker.items("ros1" if ros1 else "ros2", tfmaker.office_frames(1), transforms, [])
    message = next(m for topic, _, _, m in found if topic == "/tf_static")
    if ros1:
        return bytes(store.serialize_ros1(message, typename))
    return bytes(store.serialize_cdr(message, typename))


@pytest.mark.parametrize("encoding", list(Encoding))
def test_the_codec_reads_and_writes_the_typestores_bytes(encoding: Encoding) -> None:
    data = _typestore_bytes(encoding, TRANSFORMS, "tf2_msgs/msg/TFMessage")
    assert parse_tf(data, encoding) == TRANSFORMS
    assert serialize_tf(TRANSFORMS, encoding) == data


def test_a_leading_slash_of_ros1_tf_is_dropped_and_the_rotation_normalised() -> None:
    odd = [Transform("/odom", "/base_footprint", 3, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.05))]
    (found,) = parse_tf(serialize_tf(odd, Encoding.ROS1), Encoding.ROS1)
    assert (found.parent, found.child) == ("odom", "base_footprint")
    assert found.rotation == pytest.approx((0.0, 0.0, 0.0, 1.0))


@pytest.mark.parametrize(
    ("parent", "child", "rotation", "why"),
    [
        ("", "camera", (0.0, 0.0, 0.0, 1.0), "empty frame id"),
        ("camera", "/camera", (0.0, 0.0, 0.0, 1.0), "to itself"),
        ("base", "camera", (0.0, 0.0, 0.0, 0.5), "norm 0.5"),
        ("base", "camera", (0.0, 0.0, float("inf"), 1.0), "not finite"),
    ],
)
def test_transforms_tf2_refuses_are_refused(
    parent: str, child: str, rotation: tuple[float, float, float, float], why: str
) -> None:
    data = serialize_tf([Transform(parent, child, 0, (0.0, 0.0, 0.0), rotation)], Encoding.CDR)
    with pytest.raises(ValueError, match=why):
        parse_tf(data, Encoding.CDR)


def test_truncated_and_overlong_messages_are_refused() -> None:
    data = serialize_tf(TRANSFORMS, Encoding.CDR)
    with pytest.raises(ValueError, match="truncated TFMessage"):
        parse_tf(data[:-1], Encoding.CDR)
    with pytest.raises(ValueError, match="8 bytes past the end"):
        parse_tf(data + bytes(8), Encoding.CDR)
    with pytest.raises(ValueError, match="encapsulation"):
        parse_tf(b"\x07" + data[1:], Encoding.CDR)
    writer = Writer(Encoding.ROS1)
    writer.uint32(1)
    writer.header(0, "base")
    writer.raw(b"\x02\x00\x00\x00\xff\xfe")  # a child frame id that is not UTF-8
    writer.fields("7d", 8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="not UTF-8"):
        parse_tf(writer.finish(), Encoding.ROS1)
