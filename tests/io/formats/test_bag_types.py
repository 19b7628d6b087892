"""A bag topic written with two message types keeps both: each message keeps its own type and
definition, in ``messages()`` and in a run's output."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from bagmaker import messages as rgbd_messages
from mcap.reader import NonSeekingReader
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
