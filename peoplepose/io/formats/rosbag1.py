"""A ROS 1 bag (v2.0), read through rosbags."""

from __future__ import annotations

from pathlib import Path

from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.typesys.msg import denormalize_msgtype

from peoplepose.io.formats.bag import BROKEN_BAG, BagSource, broken
from peoplepose.io.formats.source import sorted_times
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.stored import Channel

MAGIC = b"#ROSBAG V2.0\n"


class Rosbag1Source(BagSource):
    """A ROS 1 bag (v2.0), any chunk compression rosbags reads (none, bz2, lz4)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._reader = Rosbag1Reader(path)
        try:
            self._reader.open()
        except BROKEN_BAG as err:
            raise broken(path, err) from err
        self._conns = {}
        for conn in self._reader.connections:
            self._conns.setdefault(conn.topic, []).append(conn)
        self.channels = {}
        for topic, conns in self._conns.items():
            first = conns[0]
            times = [entry.time for c in conns for entry in self._reader.indexes[c.id]]
            self.channels[topic] = Channel(
                topic=topic,
                msgtype=first.msgtype,
                message_encoding=Encoding.ROS1.value,
                schema_name=denormalize_msgtype(first.msgtype),
                schema_encoding="ros1msg",
                schema_data=first.msgdef.data.encode(),
                times=sorted_times(times),
            )
