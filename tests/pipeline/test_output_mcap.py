"""Output MCAP: PeoplePoseList round trips in CDR and ROS 1, input messages copied byte for byte,
in one log-time order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding
from peoplepose.io.messages.people import deserialize_pose_list, serialize_pose_list
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.io.recording import open_recording
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.pipeline.naming import people_topic
from peoplepose.pipeline.ordered import OrderedWriter

RNG = np.random.default_rng(1)


def people() -> PeoplePoseList:
    person = PeoplePose(
        position=(0.5, -0.25, 2.0),
        confidence=0.75,
        std_dev=0.1,
        rgb=RNG.integers(0, 256, (6, 4, 3), dtype=np.uint8),
        depth=RNG.uniform(1, 3, (6, 4)).astype(np.float32),
        user=(RNG.random((6, 4)) > 0.5).astype(np.uint8),
        offset_x=10,
        offset_y=20,
        attributes={"height_m": "1.7"},
    )
    return PeoplePoseList("table top/../x", [person, PeoplePose((1.0, 0.0, 3.0))], 1_500, "cam")


def assert_same(a: PeoplePoseList, b: PeoplePoseList) -> None:
    assert a.method == b.method and a.stamp_ns == b.stamp_ns and a.frame_id == b.frame_id
    for p, q in zip(a.poses, b.poses, strict=True):
        assert p.position == pytest.approx(q.position) and p.confidence == pytest.approx(
            q.confidence
        )
        assert (p.offset_x, p.offset_y, p.attributes) == (q.offset_x, q.offset_y, q.attributes)
        for crop in ("rgb", "depth", "user"):
            x, y = getattr(p, crop), getattr(q, crop)
            assert (x is None and y is None) or np.array_equal(x, y)


def write_people(writer: AtomicMcapWriter, people: PeoplePoseList, log_time_ns: int) -> None:
    channel = writer.typed_channel(people_topic(people.method), PEOPLE_POSE_LIST)
    writer.write(channel, log_time_ns, serialize_pose_list(people, writer.encoding))


@pytest.mark.parametrize("encoding", [Encoding.CDR, Encoding.ROS1])
def test_people_round_trip(tmp_path: Path, encoding: Encoding) -> None:
    out = tmp_path / "out.mcap"
    original = people()
    with AtomicMcapWriter(out, encoding) as writer:
        write_people(writer, original, 1_500)
    with out.open("rb") as handle:
        ((_, channel, message),) = make_reader(handle).iter_messages()
    assert channel.topic == "/people/table_top___x"
    assert_same(deserialize_pose_list(message.data, encoding), original)
    factory = Ros2Decoders() if encoding is Encoding.CDR else Ros1Decoders()
    with out.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[factory])
        decoded = [msg for _, _, _, msg in reader.iter_decoded_messages()]
    assert decoded[0].method == original.method
    assert len(decoded[0].poses) == 2 and decoded[0].poses[0].images_offsetx == 10
    assert bytes(decoded[0].poses[0].user.data) == original.poses[0].user.tobytes()


def test_nothing_is_left_after_an_error(tmp_path: Path) -> None:
    out = tmp_path / "out.mcap"
    with pytest.raises(RuntimeError), AtomicMcapWriter(out, Encoding.CDR) as writer:
        write_people(writer, people(), 1)
        raise RuntimeError
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "name",
    [
        "mcap/amber_soccer_goal_12.mcap",
        "mcap/rosbag2_talker.mcap",
        "ros1/example-bz2.bag",
        "ros1/uc3m_ar_markers.bag",
        "rosbag2/talker_db3",
    ],
)
def test_copies_real_messages_byte_for_byte(shared_data: Path, tmp_path: Path, name: str) -> None:
    out = tmp_path / "copy.mcap"
    with open_recording(shared_data / "recordings" / name) as rec:
        inputs = list(rec.messages())
        with AtomicMcapWriter(out, rec.encoding) as writer:
            ordered = OrderedWriter(writer)
            for message in inputs:
                ordered.add_input(message)
            channel = writer.typed_channel("/people/face", PEOPLE_POSE_LIST)
            empty = PeoplePoseList("face", stamp_ns=inputs[0].log_time_ns)
            ordered.add(channel, inputs[0].log_time_ns, serialize_pose_list(empty, rec.encoding))
            ordered.flush_through(None)
    with out.open("rb") as handle:
        got = [
            (c.topic, m.log_time, m.publish_time, m.data, c.message_encoding, s.name, s.data)
            for s, c, m in make_reader(handle).iter_messages()
            if c.topic != "/people/face"
        ]
    want = [
        (
            m.topic,
            m.log_time_ns,
            m.publish_time_ns,
            m.data,
            m.message_encoding,
            m.schema_name,
            m.schema_data,
        )
        for m in inputs
    ]
    assert got == sorted(want, key=lambda r: r[1])
