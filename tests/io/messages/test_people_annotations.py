"""The struct writers give the typestore's bytes, to the byte, for PeoplePoseList and its
image annotations, in CDR and ROS 1."""

from __future__ import annotations

import struct
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from people_strategies import INT16, INT32_SECONDS, people
from typestore_reference import annotations_msg, pose_list_to_msg

from peoplepose.frame import CameraModel
from peoplepose.io.messages.definitions import (
    IMAGE_ANNOTATIONS,
    PEOPLE_POSE_LIST,
    Encoding,
    deserialize,
    serialize,
)
from peoplepose.io.messages.people import pose_list_from_msg, serialize_pose_list
from peoplepose.methods import METHOD_ORDER
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.pipeline.annotations import annotations_bytes

CAMERA = CameraModel.kinect_default(320, 240)
# Stamps whose seconds fit the int32 of builtin_interfaces/Time, and any up to 2**62 (most not).
STAMPS = INT32_SECONDS | st.integers(0, 2**62)
OFFSETS = INT16 | st.integers(-(10**6), 10**6)
METHODS = st.sampled_from(METHOD_ORDER) | st.text(max_size=8)
WRITER_PEOPLE = people(STAMPS, OFFSETS, METHODS)


def outcome(write: Callable[[], bytes]) -> bytes | str:
    """The bytes written, or the struct error's name where a value does not fit its field."""
    try:
        return write()
    except struct.error as err:
        return type(err).__name__


@settings(max_examples=300, deadline=None)
@given(people=WRITER_PEOPLE, encoding=st.sampled_from(Encoding))
def test_pose_list_bytes_equal_the_typestore(people: PeoplePoseList, encoding: Encoding) -> None:
    expected = outcome(
        lambda: serialize(pose_list_to_msg(people, encoding), PEOPLE_POSE_LIST, encoding)
    )
    assert outcome(lambda: serialize_pose_list(people, encoding)) == expected


@settings(max_examples=300, deadline=None)
@given(people=WRITER_PEOPLE, encoding=st.sampled_from(Encoding))
def test_annotations_bytes_equal_the_typestore(people: PeoplePoseList, encoding: Encoding) -> None:
    with np.errstate(all="ignore"):  # projecting infinite or huge positions overflows
        message = annotations_msg(people, CAMERA, encoding)
        expected = outcome(lambda: serialize(message, IMAGE_ANNOTATIONS, encoding))
        assert outcome(lambda: annotations_bytes(people, CAMERA, encoding)) == expected


def sample() -> PeoplePoseList:
    """Two people with crops (one offset out of int16 range) and one without."""
    user = np.array([[0, 1, 1], [0, 1, 0]], np.uint8)
    depth = np.array([[np.nan, 1.5, 2.0], [0.0, -1.0, np.inf]], np.float32)
    rgb = np.arange(18, dtype=np.uint8).reshape(2, 3, 3)
    return PeoplePoseList(
        method="multimask",
        poses=[
            PeoplePose(
                position=(0.25, -0.5, 2.0),
                confidence=0.75,
                std_dev=0.125,
                orientation=(0.0, 0.0, 0.5, 0.5),
                rgb=rgb,
                depth=depth,
                user=user,
                offset_x=40_000,
                offset_y=-7,
                attributes={"activity": "walking", "gesture": "wave"},
                person_name="ana",
            ),
            PeoplePose(position=(1.0, 0.0, 3.0), user=user, offset_x=10, offset_y=20),
            PeoplePose(position=(0.0, 0.0, -1.0), person_name="behind"),
        ],
        stamp_ns=1_700_000_000_123_456_789,
        frame_id="camera_rgb_optical_frame",
    )


@pytest.mark.parametrize("encoding", list(Encoding))
def test_pose_list_bytes_round_trip(encoding: Encoding) -> None:
    expected = sample()
    data = serialize_pose_list(expected, encoding)
    assert data == serialize(pose_list_to_msg(expected, encoding), PEOPLE_POSE_LIST, encoding)
    got = pose_list_from_msg(deserialize(data, PEOPLE_POSE_LIST, encoding))
    expected.poses[0].offset_x = 32767  # int16 images_offsetx
    assert (got.method, got.stamp_ns, got.frame_id) == (
        expected.method,
        expected.stamp_ns,
        expected.frame_id,
    )
    assert len(got.poses) == len(expected.poses)
    for mine, theirs in zip(got.poses, expected.poses, strict=True):
        for name in ("position", "orientation", "confidence", "std_dev", "offset_x", "offset_y"):
            assert getattr(mine, name) == getattr(theirs, name)
        assert (mine.attributes, mine.person_name) == (theirs.attributes, theirs.person_name)
        for name in ("rgb", "depth", "user"):
            a, b = getattr(mine, name), getattr(theirs, name)
            assert (a is None) == (b is None)
            if a is not None:
                assert (a.dtype, a.shape) == (b.dtype, b.shape)
                assert np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize("encoding", list(Encoding))
def test_annotations_bytes_of_the_sample(encoding: Encoding) -> None:
    people = sample()
    message = annotations_msg(people, CAMERA, encoding)
    assert (len(message.points), len(message.circles), len(message.texts)) == (2, 2, 2)
    expected = serialize(message, IMAGE_ANNOTATIONS, encoding)
    assert annotations_bytes(people, CAMERA, encoding) == expected


@pytest.mark.parametrize(
    ("encoding", "pose_list", "annotations"),
    [
        (
            Encoding.CDR,
            "00010000 00000000 05000000 04000000 63616d00 04000000 686f6700 00000000",
            "00010000 00000000 00000000 00000000",
        ),
        (
            Encoding.ROS1,
            "00000000 00000000 05000000 03000000 63616d 03000000 686f67 00000000",
            "00000000 00000000 00000000",
        ),
    ],
)
def test_empty_list(encoding: Encoding, pose_list: str, annotations: str) -> None:
    empty = PeoplePoseList(method="hog", stamp_ns=5, frame_id="cam")
    data = serialize_pose_list(empty, encoding)
    assert data == bytes.fromhex(pose_list)
    assert data == serialize(pose_list_to_msg(empty, encoding), PEOPLE_POSE_LIST, encoding)
    notes = annotations_bytes(empty, CAMERA, encoding)
    assert notes == bytes.fromhex(annotations)
    assert notes == serialize(annotations_msg(empty, CAMERA, encoding), IMAGE_ANNOTATIONS, encoding)


@pytest.mark.parametrize("encoding", list(Encoding))
def test_a_one_row_crop_cut_from_a_wider_image_round_trips(encoding: Encoding) -> None:
    image = np.arange(2 * 5 * 3, dtype=np.uint8).reshape(2, 5, 3)
    crop = image[:1, 1:3]  # numpy calls it contiguous, yet its row stride is the image's
    people = PeoplePoseList("hog", [PeoplePose((1.0, 0.0, 2.0), rgb=crop)], stamp_ns=5)
    data = serialize_pose_list(people, encoding)
    assert data == serialize(pose_list_to_msg(people, encoding), PEOPLE_POSE_LIST, encoding)
    back = pose_list_from_msg(deserialize(data, PEOPLE_POSE_LIST, encoding))
    assert back.poses[0].rgb is not None
    assert np.array_equal(back.poses[0].rgb, crop)
