"""What a recording holds, read with the formats' reference libraries (mcap, rosbags) rather
than this package's readers, so that ``verify`` checks those readers and the writer.

A field a format does not have is None (a bag has no sequence numbers and no channel
metadata) and is not compared.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.rosbag1 import Reader as Rosbag1Reader
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.typesys.msg import denormalize_msgtype

from peoplepose.io.formats import sniff

Pairs = tuple[tuple[str, str], ...]


def digest(data: bytes | memoryview) -> bytes:
    """A short hash of some bytes: what is compared in place of the bytes themselves."""
    return hashlib.blake2b(data, digest_size=16).digest()


@dataclasses.dataclass(frozen=True)
class StoredChannel:
    """A channel as the comparison sees it: topic, message encoding, metadata and schema."""

    topic: str
    message_encoding: str
    metadata: Pairs | None
    schema_name: str
    schema_encoding: str
    schema_data: bytes | None  # a digest; None: the input stores no definition to compare


@dataclasses.dataclass(frozen=True)
class StoredMessage:
    """One message: its channel, sequence, both times and a digest of its bytes."""

    channel: StoredChannel
    sequence: int | None
    log_time: int
    publish_time: int
    data: bytes


@dataclasses.dataclass(frozen=True)
class FileRecord:
    """A metadata record (kind "metadata record") or an attachment of an MCAP file."""

    kind: str
    name: str
    fields: Pairs


@dataclasses.dataclass
class Contents:
    """Every message of a recording in file order, and its file records."""

    messages: list[StoredMessage] = dataclasses.field(default_factory=list)
    records: list[FileRecord] = dataclasses.field(default_factory=list)


def _mcap_channel(channel: Channel, schema: Schema | None) -> StoredChannel:
    return StoredChannel(
        channel.topic,
        channel.message_encoding,
        tuple(sorted(channel.metadata.items())),
        schema.name if schema else "",
        schema.encoding if schema else "",
        digest(schema.data) if schema else digest(b""),
    )


def _attachment(record: Attachment) -> FileRecord:
    fields = (
        ("media type", record.media_type),
        ("log time", str(record.log_time)),
        ("create time", str(record.create_time)),
        ("data", digest(record.data).hex()),
    )
    return FileRecord("attachment", record.name, fields)


def read_mcap(path: Path) -> Contents:
    """Every record of the MCAP at ``path`` in one pass of ``mcap``'s stream reader, CRCs
    checked (indexed or not: the summary is not consulted). Raises what ``mcap`` raises."""
    found = Contents()
    schemas: dict[int, Schema] = {}
    channels: dict[int, StoredChannel] = {}
    with path.open("rb") as handle:
        for record in StreamReader(handle, validate_crcs=True).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = _mcap_channel(record, schemas.get(record.schema_id))
            elif isinstance(record, Message):
                if record.channel_id not in channels:
                    msg = (
                        f"a message of channel {record.channel_id} comes before its channel record"
                    )
                    raise McapError(f"not a valid MCAP: {msg}")
                found.messages.append(
                    StoredMessage(
                        channels[record.channel_id],
                        record.sequence,
                        record.log_time,
                        record.publish_time,
                        digest(record.data),
                    )
                )
            elif isinstance(record, Metadata):
                items = tuple(sorted(record.metadata.items()))
                found.records.append(FileRecord("metadata record", record.name, items))
            elif isinstance(record, Attachment):
                found.records.append(_attachment(record))
    return found


def _ros1_channel(conn: Any) -> StoredChannel:
    return StoredChannel(
        conn.topic,
        "ros1",
        None,
        denormalize_msgtype(conn.msgtype),
        "ros1msg",
        digest(conn.msgdef.data.encode()),
    )


def _ros2_channel(conn: Any) -> StoredChannel:
    definition = conn.msgdef
    idl = definition.format is MessageDefinitionFormat.IDL
    return StoredChannel(
        conn.topic,
        conn.ext.serialization_format,
        None,
        conn.msgtype,
        "ros2idl" if idl else "ros2msg",
        digest(definition.data.encode()) if definition.data else None,
    )


def _bag_messages(reader: Any, channel_of: Any) -> Iterator[StoredMessage]:
    channels = {conn.id: channel_of(conn) for conn in reader.connections}
    for conn, timestamp, data in reader.messages():
        yield StoredMessage(channels[conn.id], None, timestamp, timestamp, digest(data))


def read_bag(path: Path, kind: str) -> Contents:
    """Every message of the ROS 1 bag (``kind`` "rosbag1") or ROS 2 bag folder at ``path``,
    through rosbags; a bag's publish time is its log time. Raises what rosbags raises."""
    if kind == "rosbag1":
        with Rosbag1Reader(path) as reader:
            return Contents(list(_bag_messages(reader, _ros1_channel)))
    with Rosbag2Reader(path) as reader:
        return Contents(list(_bag_messages(reader, _ros2_channel)))


def read_contents(path: Path) -> Contents:
    """What the recording at ``path`` holds, whatever its format (``sniff``)."""
    kind = sniff(path)
    return read_mcap(path) if kind == "mcap" else read_bag(path, kind)
