"""Put a recording's slice parts one after another into its final outputs."""

from __future__ import annotations

import logging
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
from mcap.exceptions import McapError
from mcap.reader import make_reader

from peoplepose.errors import IncompatiblePartsError, RecordingError
from peoplepose.io.mcap.chunks import FileRecords
from peoplepose.io.mcap.concat import concat_chunks
from peoplepose.io.mcap.summary import read_summary
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.output import PROFILE, AtomicMcapWriter
from peoplepose.metrics.tables import TABLE_SCHEMAS, write_table
from peoplepose.pipeline.detect import PART_COMPRESSION, SlicePart

log = logging.getLogger(__name__)
TABLE_KINDS = ("detections", "frames", "truth", "matches")
ENCODING_OF_PROFILE = {profile: encoding for encoding, profile in PROFILE.items()}


@dataclass(frozen=True)
class RecordingOutputs:
    """The final files of one recording."""

    mcap: Path
    tables: dict[str, Path]


def _part_files(parts: Sequence[SlicePart]) -> list[Path]:
    files = [part.mcap for part in parts if part.mcap is not None]
    if len(files) != len(parts):
        msg = f"{len(parts) - len(files)} slice part(s) have no MCAP"
        raise RecordingError(parts[0].recording if parts else "?", msg)
    return files


def concat_mcaps(files: Sequence[Path], out: Path) -> Path:
    """One MCAP from parts that cover consecutive time ranges: their chunks copied as stored,
    or, for parts whose channel ids disagree, their messages copied one by one."""
    try:
        return concat_chunks(files, out)
    except IncompatiblePartsError as err:
        log.warning("%s; copying the parts message by message", err)
    return concat_messages(files, out)


def _file_records(file: Path) -> FileRecords:
    """A part's metadata and attachment records, by its summary's indexes."""
    with file.open("rb") as handle:
        summary = read_summary(handle, handle.seek(0, 2))
    if summary is None:
        return FileRecords()
    return FileRecords(file, tuple(summary.metadata_indexes), tuple(summary.attachment_indexes))


def concat_messages(files: Sequence[Path], out: Path) -> Path:
    """One MCAP from parts, their messages copied in file order (each part is in log-time
    order and the parts cover consecutive time ranges), each channel with its schema (or
    none), metadata and sequence numbers; the parts' metadata and attachments are copied."""
    with files[0].open("rb") as handle:
        profile = make_reader(handle).get_header().profile
    encoding = ENCODING_OF_PROFILE.get(profile, Encoding.CDR)
    with AtomicMcapWriter(out, encoding, PART_COMPRESSION, profile) as writer:
        for file in files:
            try:
                writer.copy_file_records(_file_records(file))
                with file.open("rb") as handle:
                    reader = make_reader(handle)
                    for schema, channel, message in reader.iter_messages(log_time_order=False):
                        sid = (
                            0
                            if schema is None
                            else writer.schema(schema.name, schema.encoding, schema.data)
                        )
                        cid = writer.channel(
                            channel.topic, channel.message_encoding, sid, channel.metadata
                        )
                        writer.write(
                            cid,
                            message.log_time,
                            message.data,
                            message.publish_time,
                            message.sequence,
                        )
            except (McapError, ValueError, struct.error) as err:
                raise RecordingError(file, f"slice part cannot be read: {err}") from err
    return out


def concat_tables(parts: Sequence[SlicePart], kind: str, out: Path) -> Path:
    """One table of a recording from its slices' part tables, in slice order (a single part
    is renamed into place)."""
    if len(parts) == 1 and kind in parts[0].tables:
        return parts[0].tables[kind].replace(out)
    schema = TABLE_SCHEMAS[kind]
    tables = [
        pq.read_table(part.tables[kind], schema=schema) for part in parts if kind in part.tables
    ]
    table = pa.concat_tables(tables) if tables else schema.empty_table()
    write_table(table, out)
    return out


def assemble(stem: str, parts: Sequence[SlicePart], out_dir: Path) -> RecordingOutputs:
    """Write DIR/<stem>.mcap and DIR/{detections,frames,truth,matches}/<stem>.parquet.

    A recording done in one slice has its part MCAP renamed into place; several slices are
    copied one after another.
    """
    tables = {}
    for kind in TABLE_KINDS:
        (out_dir / kind).mkdir(parents=True, exist_ok=True)
        tables[kind] = concat_tables(parts, kind, out_dir / kind / f"{stem}.parquet")
    files = _part_files(parts)
    out = out_dir / f"{stem}.mcap"
    if len(files) == 1:
        files[0].replace(out)
    else:
        concat_mcaps(files, out)
    return RecordingOutputs(mcap=out, tables=tables)
