"""Read back a few frames of an output MCAP: the RGB image and every method's people."""

from __future__ import annotations

import struct
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from mcap.exceptions import McapError
from mcap.reader import make_reader

from peoplepose.errors import RecordingError
from peoplepose.io.decoding import DESERIALISE_ERRORS
from peoplepose.io.messages.definitions import Encoding, deserialize, stamp_of
from peoplepose.io.messages.people import deserialize_pose_list
from peoplepose.people import PeoplePoseList

IMAGE_SCHEMAS = {"sensor_msgs/msg/Image", "sensor_msgs/Image"}
COLOUR_ORDER = {"rgb8": (0, 1, 2), "rgba8": (0, 1, 2), "bgr8": (2, 1, 0), "bgra8": (2, 1, 0)}
WIRE = {"cdr": Encoding.CDR, "ros1": Encoding.ROS1}
WINDOW_NS = 100_000_000
LAG_NS = 1_000_000_000  # how far a list's log time may trail its stamp (recorder latency)


@dataclass
class Snapshot:
    """One frame read back: its RGB image (None if none was found) and people per method."""

    stamp_ns: int
    rgb: npt.NDArray[np.uint8] | None = None
    people: dict[str, PeoplePoseList] = field(default_factory=dict)
    rgb_offset_ns: int = WINDOW_NS + 1


def image_to_rgb(message: Any) -> npt.NDArray[np.uint8] | None:
    """A decoded sensor_msgs/Image as HxWx3 RGB, or None if it is not a colour encoding."""
    order = COLOUR_ORDER.get(str(message.encoding))
    if order is None or message.height == 0 or message.width == 0:
        return None
    height, width, step = int(message.height), int(message.width), int(message.step)
    channels = 4 if message.encoding.endswith("a8") else 3
    data = np.asarray(message.data, np.uint8)
    if data.size < height * step or step < width * channels:
        return None
    rows = data[: height * step].reshape(height, step)[:, : width * channels]
    pixels = rows.reshape(height, width, channels)
    return np.ascontiguousarray(pixels[:, :, list(order)])


def _messages(
    path: Path, topics: list[str], stamps: Collection[int], after_ns: int = WINDOW_NS
) -> Iterator[tuple[Any, Any, Any]]:
    """The messages of ``topics`` logged from 0.1 s before each stamp to ``after_ns`` after."""
    with path.open("rb") as stream:
        reader = make_reader(stream)
        for stamp in sorted(stamps):
            start, end = max(stamp - WINDOW_NS, 0), stamp + after_ns + 1
            yield from reader.iter_messages(topics=topics, starting_at=start, ending_before=end)


def read_snapshots(path: Path, stamps: Collection[int], methods: Collection[str]) -> list[Snapshot]:
    """The RGB image nearest each stamp (within 0.1 s) and the people of ``methods`` at it.

    People lists are found by their header stamp (the frame's), not their log time: a run
    logs them at the depth message's log time, which trails the stamp in a recorded log.
    Raises FileNotFoundError when ``path`` is not a file, RecordingError when its summary
    cannot be read or it has none.
    """
    if not path.is_file():
        raise FileNotFoundError(2, "no such file", str(path))
    snapshots = {s: Snapshot(s) for s in stamps}
    try:
        with path.open("rb") as stream:
            summary = make_reader(stream).get_summary()
    except (McapError, struct.error, OSError, ValueError) as err:
        raise RecordingError(path, f"not a readable MCAP: {err}") from err
    if summary is None:
        raise RecordingError(path, "the MCAP has no summary section")
    image_topics, people_topics = [], []
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        name = "" if schema is None else schema.name
        if channel.message_encoding not in WIRE:
            continue
        if name in IMAGE_SCHEMAS:
            image_topics.append(channel.topic)
        elif name.endswith("PeoplePoseList") and channel.topic.removeprefix("/people/") in methods:
            people_topics.append(channel.topic)
    for _, channel, message in _messages(path, people_topics, snapshots, LAG_NS):
        people = deserialize_pose_list(message.data, WIRE[channel.message_encoding])
        if people.stamp_ns in snapshots:
            snapshots[people.stamp_ns].people[people.method] = people
    for _, channel, message in _messages(path, image_topics, snapshots):
        try:
            image = deserialize(
                message.data, "sensor_msgs/msg/Image", WIRE[channel.message_encoding]
            )
        except DESERIALISE_ERRORS:  # e.g. a per-message-compressed input image: skip it
            continue
        stamp = stamp_of(image.header)
        for snapshot in snapshots.values():
            offset = abs(stamp - snapshot.stamp_ns)
            if offset < snapshot.rgb_offset_ns and (rgb := image_to_rgb(image)) is not None:
                snapshot.rgb, snapshot.rgb_offset_ns = rgb, offset
    return [snapshots[s] for s in sorted(snapshots)]
