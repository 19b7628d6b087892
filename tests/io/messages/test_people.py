"""The PeoplePoseList codec: the struct writer gives the typestore's bytes, to the byte, in CDR
and ROS 1; the in-place reader agrees with the typestore and refuses what it cannot read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from people_strategies import WRITER_PEOPLE, people, sample_people
from rosbags.serde import SerdeError
from typestore_reference import outcome, pose_list_to_msg

from peoplepose.io import recording
from peoplepose.io.messages.definitions import (
    PEOPLE_POSE_LIST,
    Encoding,
    deserialize,
    serialize,
    typestore,
)
from peoplepose.io.messages.people import parse_pose_list, pose_list_from_msg, serialize_pose_list
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.synth import write_recording

WIRES = ["cdr", "cdr-big", "ros1"]


def wire_bytes(people: PeoplePoseList, wire: str) -> tuple[bytes, Encoding]:
    """``people`` serialised in one wire format (CDR little- or big-endian, or ROS 1)."""
    encoding = Encoding.ROS1 if wire == "ros1" else Encoding.CDR
    message = pose_list_to_msg(people, encoding)
    if wire == "cdr-big":
        big = typestore(encoding).serialize_cdr(message, PEOPLE_POSE_LIST, little_endian=False)
        return bytes(big), encoding
    return serialize(message, PEOPLE_POSE_LIST, encoding), encoding


def assert_same(parsed: PeoplePoseList | None, expected: PeoplePoseList) -> None:
    """Field by field, arrays with their dtype, NaN equal to NaN."""
    assert parsed is not None
    assert (parsed.method, parsed.stamp_ns, parsed.frame_id, parsed.available) == (
        expected.method,
        expected.stamp_ns,
        expected.frame_id,
        expected.available,
    )
    assert len(parsed.poses) == len(expected.poses)
    for got, want in zip(parsed.poses, expected.poses, strict=True):
        for name in ("position", "orientation", "confidence", "std_dev"):
            assert np.array_equal(getattr(got, name), getattr(want, name), equal_nan=True)
        for name in ("offset_x", "offset_y", "attributes", "person_name"):
            assert getattr(got, name) == getattr(want, name)
        for name in ("rgb", "depth", "user"):
            mine, theirs = getattr(got, name), getattr(want, name)
            assert (mine is None) == (theirs is None)
            if mine is not None:
                assert (mine.dtype, mine.shape) == (theirs.dtype, theirs.shape)
                assert np.array_equal(mine, theirs, equal_nan=mine.dtype.kind == "f")


def through_typestore(raw: bytes, encoding: Encoding) -> PeoplePoseList:
    return pose_list_from_msg(deserialize(raw, PEOPLE_POSE_LIST, encoding))


@settings(max_examples=150, deadline=None)
@given(people=people(), wire=st.sampled_from(WIRES))
def test_parse_pose_list_equals_the_typestore(people: PeoplePoseList, wire: str) -> None:
    raw, encoding = wire_bytes(people, wire)
    assert_same(parse_pose_list(raw, encoding), through_typestore(raw, encoding))
    assert_same(parse_pose_list(memoryview(raw), encoding), through_typestore(raw, encoding))


def sample(with_crops: bool = True) -> PeoplePoseList:
    crop = np.arange(6, dtype=np.uint8).reshape(2, 3)
    pose = PeoplePose(
        position=(1.0, 2.0, 3.0),
        confidence=0.5,
        rgb=np.stack([crop] * 3, axis=-1) if with_crops else None,
        depth=crop.astype(np.float32) if with_crops else None,
        user=crop if with_crops else None,
        attributes={"activity": "walking"},
        person_name="ana",
    )
    return PeoplePoseList(method="ground_truth", poses=[pose, pose], stamp_ns=5, frame_id="cam")


@pytest.mark.parametrize("wire", WIRES)
def test_parse_pose_list_refuses_truncated_or_padded_bytes(wire: str) -> None:
    raw, encoding = wire_bytes(sample(), wire)
    for cut in range(len(raw)):
        assert parse_pose_list(raw[:cut], encoding) is None
    assert parse_pose_list(raw + bytes(4), encoding) is None
    if encoding is Encoding.CDR:
        for pad in range(1, 4):
            assert_same(
                parse_pose_list(raw + bytes(pad), encoding), through_typestore(raw, encoding)
            )
    else:
        assert parse_pose_list(raw + bytes(1), encoding) is None


@pytest.mark.parametrize("wire", WIRES)
def test_parse_pose_list_refuses_what_the_typestore_refuses(wire: str) -> None:
    raw, encoding = wire_bytes(sample(), wire)
    bad_text = raw.replace(b"walking", b"walk\xffng")
    with pytest.raises(SerdeError, match="utf-8"):
        through_typestore(bad_text, encoding)
    assert parse_pose_list(bad_text, encoding) is None
    order = ">" if wire == "cdr-big" else "<"
    half = np.array(0.5, order + "f4").tobytes()
    nan_confidence = raw.replace(half, np.array(np.nan, order + "f4").tobytes(), 1)
    with pytest.raises(ValueError, match="confidence"):
        through_typestore(nan_confidence, encoding)
    assert parse_pose_list(nan_confidence, encoding) is None
    if encoding is Encoding.CDR:
        assert parse_pose_list(b"\x07" + raw[1:], encoding) is None


def test_recording_ground_truth_through_the_fast_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = write_recording(
        tmp_path / "lab.mcap", scene="lab", frames=5, seed=1, width=80, height=60
    )
    parsed: list[PeoplePoseList] = []

    def spy(data: bytes | memoryview, encoding: Encoding) -> PeoplePoseList | None:
        result = parse_pose_list(data, encoding)
        if result is not None:
            parsed.append(result)
        return result

    monkeypatch.setattr(recording, "parse_pose_list", spy)
    with recording.open_recording(path) as rec:
        fast = [frame.ground_truth for frame in rec.frames()]
    monkeypatch.setattr(recording, "parse_pose_list", lambda data, encoding: None)
    with recording.open_recording(path) as rec:
        slow = [frame.ground_truth for frame in rec.frames()]
    assert len(parsed) == len(fast) == len(slow) == 5
    assert any(truth is not None and truth.poses for truth in slow)
    for got, want in zip(fast, slow, strict=True):
        assert got is not None and want is not None
        assert_same(got, want)


@settings(max_examples=300, deadline=None)
@given(people=WRITER_PEOPLE, encoding=st.sampled_from(Encoding))
def test_pose_list_bytes_equal_the_typestore(people: PeoplePoseList, encoding: Encoding) -> None:
    expected = outcome(
        lambda: serialize(pose_list_to_msg(people, encoding), PEOPLE_POSE_LIST, encoding)
    )
    assert outcome(lambda: serialize_pose_list(people, encoding)) == expected


@pytest.mark.parametrize("encoding", list(Encoding))
def test_pose_list_bytes_round_trip(encoding: Encoding) -> None:
    expected = sample_people()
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


@pytest.mark.parametrize(
    ("encoding", "pose_list"),
    [
        (Encoding.CDR, "00010000 00000000 05000000 04000000 63616d00 04000000 686f6700 00000000"),
        (Encoding.ROS1, "00000000 00000000 05000000 03000000 63616d 03000000 686f67 00000000"),
    ],
)
def test_empty_list(encoding: Encoding, pose_list: str) -> None:
    empty = PeoplePoseList(method="hog", stamp_ns=5, frame_id="cam")
    data = serialize_pose_list(empty, encoding)
    assert data == bytes.fromhex(pose_list)
    assert data == serialize(pose_list_to_msg(empty, encoding), PEOPLE_POSE_LIST, encoding)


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
