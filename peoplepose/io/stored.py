"""What a recording stores, whatever its format: its channels and its messages as stored."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

Payload: TypeAlias = bytes | memoryview
"""A stored message payload: bytes, or a view into the decompressed chunk holding it."""


@dataclass(frozen=True, slots=True)
class RawMessage:
    """One input message exactly as stored, with what an MCAP schema record needs.

    ``data`` is a memoryview into its decompressed chunk when the file is read chunk by chunk
    (no copy per message); ``bytes(message.data)`` gives a copy of its own.
    """

    topic: str
    log_time_ns: int
    publish_time_ns: int
    data: Payload
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes


@dataclass(frozen=True)
class Channel:
    """One topic as stored: its type, wire format, schema and the log time of each message."""

    topic: str
    msgtype: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    times: npt.NDArray[np.int64]
    channel_id: int | None = None
    schema_id: int | None = None

    def message(self, log_time_ns: int, publish_time_ns: int, data: Payload) -> RawMessage:
        """One stored message of this channel."""
        return RawMessage(
            self.topic,
            log_time_ns,
            publish_time_ns,
            data,
            self.message_encoding,
            self.schema_name,
            self.schema_encoding,
            self.schema_data,
        )
