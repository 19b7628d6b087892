"""The plain records a recording is made of: its streams and its messages as stored."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeAlias

Payload: TypeAlias = bytes | memoryview
"""A stored message payload: bytes, or a view into the decompressed chunk holding it."""


@dataclass(frozen=True)
class StreamInfo:
    """One topic of a recording; ``msgtype`` is normalised to ``pkg/msg/Type``."""

    topic: str
    msgtype: str
    role: str | None
    encoding: str | None
    count: int
    first_ns: int
    last_ns: int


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
