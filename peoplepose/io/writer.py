"""The output MCAP of one run: input messages copied unchanged plus /people/<method> channels."""

from __future__ import annotations

import re
from pathlib import Path
from types import TracebackType

from peoplepose.io.mcapout import AtomicMcapWriter
from peoplepose.io.msgs import PEOPLE_POSE_LIST, Encoding, serialize, serialize_pose_list
from peoplepose.io.raw import RawMessage
from peoplepose.people import PeoplePoseList

PEOPLE_PREFIX = "/people/"
_UNSAFE = re.compile(r"[^A-Za-z0-9_]+")


def people_topic(method: str) -> str:
    """``/people/<method>`` with the method reduced to letters, digits and underscores."""
    name = _UNSAFE.sub("_", method).strip("_")
    if not name:
        name = "unnamed"
    if name[0].isdigit():
        name = f"m_{name}"
    return PEOPLE_PREFIX + name


class OutputRecording:
    """Writes one run's output MCAP atomically: nothing appears at ``path`` until close."""

    def __init__(self, path: Path, encoding: Encoding) -> None:
        self.path = Path(path)
        self.encoding = encoding
        self._writer = AtomicMcapWriter(self.path, encoding)
        self._copied: dict[tuple[str, str, str, str, bytes], int] = {}
        self._typed: dict[tuple[str, str], int] = {}

    def copy(self, message: RawMessage) -> None:
        """Append an input message unchanged (topic, schema, encoding, bytes, both times)."""
        key = (
            message.topic,
            message.message_encoding,
            message.schema_name,
            message.schema_encoding,
            message.schema_data,
        )
        channel = self._copied.get(key)
        if channel is None:
            schema = self._writer.schema(
                message.schema_name, message.schema_encoding, message.schema_data
            )
            channel = self._writer.channel(message.topic, message.message_encoding, schema)
            self._copied[key] = channel
        self._writer.write(channel, message.log_time_ns, message.data, message.publish_time_ns)

    def _channel(self, topic: str, typename: str) -> int:
        key = (topic, typename)
        if key not in self._typed:
            self._typed[key] = self._writer.typed_channel(topic, typename)
        return self._typed[key]

    def write_people(self, people: PeoplePoseList, log_time_ns: int) -> None:
        """Append one PeoplePoseList on ``/people/<method>``."""
        channel = self._channel(people_topic(people.method), PEOPLE_POSE_LIST)
        self._writer.write(channel, log_time_ns, serialize_pose_list(people, self.encoding))

    def write(self, topic: str, typename: str, message: object, log_time_ns: int) -> None:
        """Append any message of a type the package's typestore knows (``pkg/msg/T``)."""
        channel = self._channel(topic, typename)
        self._writer.write(channel, log_time_ns, serialize(message, typename, self.encoding))

    def close(self) -> None:
        """Finish the file and move it into place."""
        self._writer.close()

    def abort(self) -> None:
        """Drop the unfinished output."""
        self._writer.abort()

    def __enter__(self) -> OutputRecording:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
