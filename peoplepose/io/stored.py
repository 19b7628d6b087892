"""What a recording stores, whatever its format: its channels and its messages as stored."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

Payload: TypeAlias = bytes | memoryview
"""A stored message payload: bytes, or a view into the decompressed chunk holding it."""


@dataclass(frozen=True, slots=True)
class RawMessage:
    """One input message exactly as stored, with what an MCAP schema record needs.

    ``data`` is a memoryview into its decompressed chunk when the file is read chunk by chunk
    (no copy per message); ``bytes(message.data)`` gives a copy of its own. ``channel`` is the
    stored channel the message belongs to (its id, metadata and schema: a topic may have
    several), ``sequence`` its stored sequence number (0 where the format has none).
    """

    topic: str
    log_time_ns: int
    publish_time_ns: int
    data: Payload
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    sequence: int = 0
    channel: Channel | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, eq=False)
class Channel:
    """One stored channel (or, in ``Source.channels``, one topic): its type, wire format,
    schema, metadata and the log time of each message.

    ``channel_id`` is the id in the file (a bag's: the channel's place among the bag's);
    ``schema_id`` 0 means no schema.
    """

    topic: str
    msgtype: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_data: bytes
    times: npt.NDArray[np.int64]
    channel_id: int | None = None
    schema_id: int | None = None
    metadata: Mapping[str, str] = field(default_factory=dict)

    def message(
        self, log_time_ns: int, publish_time_ns: int, data: Payload, sequence: int = 0
    ) -> RawMessage:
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
            sequence,
            self,
        )
