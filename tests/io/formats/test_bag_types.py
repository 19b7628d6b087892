"""A bag topic written with two message types keeps both: each message keeps its own type and
definition, in ``messages()`` and in a run's output."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from bagmaker import messages as rgbd_messages
from mcap.reader import NonSeekingReader, make_reader
from mcap.writer import Writer
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2

from peoplepose.io.messages.definitions import Encoding, typestore
from peoplepose.io.recording import open_recording
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings

TYPES = ("std_msgs/msg/String", "std_msgs/msg/Int32")


def two_type_bag(path: Path, kind: str) -> Path:
    """An RGB-D bag of ``kind`` (ros1, ros2-sqlite3, ros2-mcap) whose topic /mixed carries a
    String and an Int32 connection, three messages each."""
    encoding = Encoding.ROS1 if kind == "ros1" else Encoding.CDR
    store = typestore(encoding)
    types = store.types
    writer: Any = (
        Writer1(path)
        if kind == "ros1"
        else Writer2(
            path,
            version=9,
            storage_plugin=StoragePlugin.MCAP if kind == "ros2-mcap" else StoragePlugin.SQLITE3,
        )
    )
    serialize = store.serialize_ros1 if kind == "ros1" else store.serialize_cdr
    items = rgbd_messages(encoding, "rgb8")
    start = min(time for _, _, time, _ in items)
    for i in range(3):
        items.append(("/mixed", TYPES[0], start + 10 * i + 1, types[TYPES[0]](data=f"w{i}")))
        items.append(("/mixed", TYPES[1], start + 10 * i + 2, types[TYPES[1]](data=i)))
    with writer:
        conns: dict[tuple[str, str], Any] = {}
        for topic, typename, time, msg in sorted(items, key=lambda item: item[2]):
            if (topic, typename) not in conns:
                conns[topic, typename] = writer.add_connection(topic, typename, typestore=store)
            writer.write(conns[topic, typename], time, serialize(msg, typename))
    return path


KINDS = ["ros1", "ros2-sqlite3", "ros2-mcap"]


@pytest.mark.parametrize("kind", KINDS)
def test_both_types_of_a_topic_are_kept(tmp_path: Path, kind: str) -> None:
    bag = two_type_bag(tmp_path / ("in.bag" if kind == "ros1" else "in"), kind)
    with open_recording(bag) as rec:
        mixed = [m for m in rec.messages() if m.topic == "/mixed"]
        channels = [c.msgtype for c in rec.stored_channels() if c.topic == "/mixed"]
    assert channels == list(TYPES)
    names = [m.schema_name.replace("/msg/", "/") for m in mixed]
    assert names == ["std_msgs/String", "std_msgs/Int32"] * 3
    assert all(b"data" in m.schema_data for m in mixed)
    assert [m.channel.msgtype for m in mixed if m.channel] == list(TYPES) * 3
    result = run([bag], tmp_path / "out", RunSettings(detectors=("multimask",)), jobs=1)
    assert not result.failures
    with (tmp_path / "out" / f"{bag.stem}.mcap").open("rb") as handle:
        out = [
            (schema.name.replace("/msg/", "/") if schema else "", message.data)
            for schema, channel, message in NonSeekingReader(handle).iter_messages()
            if channel.topic == "/mixed"
        ]
    assert out == [(name, bytes(m.data)) for name, m in zip(names, mixed, strict=True)]


def _with_sequences(storage: Path) -> list[tuple[str, str, int, bytes]]:
    """Rewrite a bag's MCAP storage file as rosbag2 writes one, each message with a sequence
    number (rosbags writes 0), the channels' metadata kept; its (topic, QoS metadata,
    sequence, data) in log-time order."""
    with storage.open("rb") as handle:
        stored = list(make_reader(handle).iter_messages())
    with storage.open("wb") as sink:
        writer = Writer(sink)
        writer.start(profile="ros2", library="rosbag2")
        ids: dict[int, int] = {}
        for number, (schema, channel, message) in enumerate(stored):
            assert schema is not None
            if channel.id not in ids:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, sid, channel.metadata
                )
            writer.add_message(
                ids[channel.id], message.log_time, message.data, message.publish_time, number + 1
            )
        writer.finish()
    with storage.open("rb") as handle:
        return [
            (c.topic, c.metadata["offered_qos_profiles"], m.sequence, m.data)
            for _, c, m in NonSeekingReader(handle).iter_messages()
        ]


def test_a_ros2_mcap_bag_keeps_its_sequences_and_channel_metadata(tmp_path: Path) -> None:
    bag = two_type_bag(tmp_path / "in", "ros2-mcap")
    (storage,) = bag.glob("*.mcap")
    expected = _with_sequences(storage)
    assert {seq for _, _, seq, _ in expected} == set(range(1, len(expected) + 1))
    assert all(qos for _, qos, _, _ in expected)
    result = run([bag], tmp_path / "out", RunSettings(detectors=("multimask",)), jobs=1)
    assert not result.failures
    with (tmp_path / "out" / "in.mcap").open("rb") as handle:
        found = [
            (c.topic, c.metadata.get("offered_qos_profiles"), m.sequence, m.data)
            for _, c, m in NonSeekingReader(handle).iter_messages()
            if not c.topic.startswith("/people/")
        ]
    assert found == expected
