"""Put MCAP files that cover consecutive time ranges one after another, chunks copied as stored.

Nothing is decompressed or compressed again: each part's metadata and attachment records, then
its chunk records and message indexes, are copied byte for byte, a run of back-to-back chunks
in one in-kernel copy (``McapWriter.copy_chunk_run``), under one new summary. The parts
must give each channel and schema id the same meaning.
"""

from __future__ import annotations

import struct
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.records import Channel, ChunkIndex, Header, Schema
from mcap.summary import Summary

from peoplepose.atomicfile import atomic_path
from peoplepose.errors import IncompatiblePartsError, RecordingError
from peoplepose.io.mcap.chunks import (
    FileRecords,
    chunk_run_end,
    index_counts,
    read_message_indexes,
)
from peoplepose.io.mcap.summary import read_header, read_summary
from peoplepose.io.mcap.writer import McapWriter
from peoplepose.io.output import WritebackWriter


def _summary(path: Path) -> tuple[Header, Summary]:
    try:
        with path.open("rb") as handle:
            summary = read_summary(handle, handle.seek(0, 2))
            header = read_header(handle)
    except OSError as err:
        raise RecordingError(path, f"slice part cannot be read: {err.strerror or err}") from err
    except (McapError, ValueError, struct.error, EOFError) as err:
        raise RecordingError(path, f"slice part cannot be read: {err}") from err
    if summary is None:
        raise RecordingError(path, "slice part has no summary section")
    return header, summary


def _merge(table: dict[int, Any], part: dict[int, Any], path: Path) -> None:
    """Add a part's schemas (or channels) to ``table``; an id must keep its meaning."""
    for key, record in part.items():
        if table.setdefault(key, record) != record:
            msg = f"id {key} is {record} here but {table[key]} in an earlier part"
            raise IncompatiblePartsError(path, msg)


def _back_to_back(chunks: Sequence[ChunkIndex]) -> list[list[ChunkIndex]]:
    """Chunks in file order, grouped into runs that follow each other with nothing between
    (each chunk record followed by its message indexes)."""
    runs: list[list[ChunkIndex]] = []
    for index in sorted(chunks, key=lambda c: c.chunk_start_offset):
        if runs and chunk_run_end(runs[-1][-1]) == index.chunk_start_offset:
            runs[-1].append(index)
        else:
            runs.append([index])
    return runs


def concat_chunks(files: Sequence[Path], out: Path) -> Path:
    """Write ``out`` from ``files`` in order; raises IncompatiblePartsError when ids disagree."""
    summaries = [_summary(path) for path in files]
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    for path, (_, summary) in zip(files, summaries, strict=True):
        _merge(schemas, summary.schemas, path)
        _merge(channels, summary.channels, path)
    with atomic_path(out) as tmp, WritebackWriter(tmp) as dst:
        writer = McapWriter(dst)
        header = summaries[0][0]
        writer.start(header.profile, header.library)
        for schema in schemas.values():
            writer.add_schema(schema.name, schema.encoding, schema.data, schema.id)
        for channel in channels.values():
            writer.add_channel(
                channel.topic,
                channel.message_encoding,
                channel.schema_id,
                channel.metadata,
                channel.id,
            )
        for path, (_, summary) in zip(files, summaries, strict=True):
            with path.open("rb") as src:
                try:
                    records = FileRecords(
                        path, tuple(summary.metadata_indexes), tuple(summary.attachment_indexes)
                    )
                    writer.copy_file_records(src, records)
                    for run in _back_to_back(summary.chunk_indexes):
                        counts: Counter[int] = Counter()
                        for index in run:
                            counts.update(index_counts(read_message_indexes(src, index)))
                        writer.copy_chunk_run(src, run, counts)
                except EOFError as err:
                    raise RecordingError(path, f"slice part cannot be read: {err}") from err
        writer.finish()
    return out
