"""A ROS 1 bag (v2.0), read through rosbags."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.typesys.msg import denormalize_msgtype

from peoplepose.io.formats.bag import BROKEN_BAG, BagSource, broken, type_channels
from peoplepose.io.formats.source import by_topic, sorted_times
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
        try:
            self._channel_of = type_channels(self._reader.connections, self._channel)
        except BROKEN_BAG as err:  # a type name not of the form pkg/Type fails an assert
            self._reader.close()
            raise broken(path, err) from err
        self._conns = {}
        for conn in self._reader.connections:
            self._conns.setdefault(conn.topic, []).append(conn)
        self.stored_channels = list(self._channel_of.values())
        self.channels = by_topic(self.stored_channels)

    def _channel(self, topic: str, msgtype: str, conns: list[Any], number: int) -> Channel:
        """The channel of one message type on ``topic``: its connections' messages."""
        times = [entry.time for c in conns for entry in self._reader.indexes[c.id]]
        return Channel(
            topic=topic,
            msgtype=msgtype,
            message_encoding=Encoding.ROS1.value,
            schema_name=denormalize_msgtype(msgtype),
            schema_encoding="ros1msg",
            schema_data=conns[0].msgdef.data.encode(),
            times=sorted_times(times),
            channel_id=number,
        )
