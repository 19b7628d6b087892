"""Merge a recording's slice parts with its input messages into the final outputs."""

from __future__ import annotations

import heapq
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
from mcap.reader import make_reader
from mcap.writer import CompressionType

from peoplepose.errors import RecordingError
from peoplepose.io.mcapout import AtomicMcapWriter
from peoplepose.io.recording import RawMessage, open_recording
from peoplepose.metrics.tables import TABLE_SCHEMAS, write_table
from peoplepose.pipeline.detect import SlicePart
from peoplepose.pipeline.settings import RunSettings

INPUT_FIRST, PEOPLE_AFTER = 0, 1
OUTPUT_COMPRESSION = CompressionType.LZ4
TABLE_KINDS = ("detections", "frames", "truth")


@dataclass(frozen=True)
class RecordingOutputs:
    """The final files of one recording."""

    mcap: Path
    tables: dict[str, Path]


def part_messages(path: Path) -> Iterator[RawMessage]:
    """The messages of a side part MCAP in log-time order."""
    with path.open("rb") as handle:
        reader = make_reader(handle)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            if schema is None:
                raise RecordingError(path, f"channel {channel.topic} has no schema")
            yield RawMessage(
                topic=channel.topic,
                log_time_ns=message.log_time,
                publish_time_ns=message.publish_time,
                data=message.data,
                message_encoding=channel.message_encoding,
                schema_name=schema.name,
                schema_encoding=schema.encoding,
                schema_data=schema.data,
            )


def _keyed(
    messages: Iterator[RawMessage], priority: int
) -> Iterator[tuple[int, int, int, RawMessage]]:
    for seq, message in enumerate(messages):
        yield message.log_time_ns, priority, seq, message


def merged_messages(
    path: Path, settings: RunSettings, parts: Sequence[SlicePart]
) -> Iterator[RawMessage]:
    """Input messages and people messages in one log-time order (input first on ties)."""

    def people() -> Iterator[RawMessage]:
        for part in parts:
            if part.people_mcap is not None:
                yield from part_messages(part.people_mcap)

    with open_recording(path, **settings.topics()) as recording:
        streams = (_keyed(recording.messages(), INPUT_FIRST), _keyed(people(), PEOPLE_AFTER))
        for *_, message in heapq.merge(*streams, key=lambda item: item[:3]):
            yield message


def write_output_mcap(
    path: Path, out: Path, settings: RunSettings, parts: Sequence[SlicePart]
) -> Path:
    """The output MCAP: every input message unchanged plus the ``/people/*`` channels."""
    with open_recording(path, **settings.topics()) as recording:
        encoding = recording.encoding
    with AtomicMcapWriter(out, encoding, OUTPUT_COMPRESSION) as writer:
        for message in merged_messages(path, settings, parts):
            schema = writer.schema(
                message.schema_name, message.schema_encoding, message.schema_data
            )
            channel = writer.channel(message.topic, message.message_encoding, schema)
            writer.write(channel, message.log_time_ns, message.data, message.publish_time_ns)
    return out


def concat_tables(parts: Sequence[SlicePart], kind: str, out: Path) -> Path:
    """One table of a recording from its slices' part tables, in slice order."""
    schema = TABLE_SCHEMAS[kind]
    tables = [
        pq.read_table(part.tables[kind], schema=schema) for part in parts if kind in part.tables
    ]
    table = pa.concat_tables(tables) if tables else schema.empty_table()
    write_table(table, out)
    return out


def assemble(
    path: Path, stem: str, settings: RunSettings, parts: Sequence[SlicePart], out_dir: Path
) -> RecordingOutputs:
    """Write DIR/<stem>.mcap and DIR/{detections,frames,truth}/<stem>.parquet."""
    tables = {}
    for kind in TABLE_KINDS:
        (out_dir / kind).mkdir(parents=True, exist_ok=True)
        tables[kind] = concat_tables(parts, kind, out_dir / kind / f"{stem}.parquet")
    mcap = write_output_mcap(path, out_dir / f"{stem}.mcap", settings, parts)
    return RecordingOutputs(mcap=mcap, tables=tables)
