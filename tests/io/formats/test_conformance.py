"""The MCAP format's conformance suite (../shared/data/mcap-conformance), whole: every CDR
layout reads as the ``mcap`` library's NonSeekingReader reads it, the summary-complete ones
through their summary; every file of both halves opens for ``info``; the toy-encoded half
gives the records the suite expects."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import NonSeekingReader
from mcap.records import Attachment, Metadata

from peoplepose.commands.info import describe
from peoplepose.io.formats.mcap import McapSource
from peoplepose.io.recording import open_recording
from peoplepose.io.stored import RawMessage

SUMMARY_COMPLETE = {"ch", "chx", "mx", "rch", "rsh"}
"""The tags of a file whose summary indexes every chunk and repeats every channel and schema
(a schemaless message's file has no schema to repeat)."""


def _summary_complete(path: Path) -> bool:
    tags = set(path.stem.split("-")[1:])
    if path.parent.name == "OneSchemalessMessage":
        tags.add("rsh")
    return tags >= SUMMARY_COMPLETE


def _suite(shared_data: Path, half: str) -> list[Path]:
    files = sorted((shared_data / "mcap-conformance" / half).rglob("*.mcap"))
    assert len(files) == 416
    return files


def _reference(path: Path) -> list[tuple[Any, ...]]:
    """What NonSeekingReader gives in log-time order (a stable sort of the file order)."""
    with path.open("rb") as handle:
        return [
            (
                channel.topic,
                channel.id,
                channel.message_encoding,
                dict(channel.metadata),
                schema.name if schema else "",
                schema.encoding if schema else "",
                bytes(schema.data) if schema else b"",
                message.log_time,
                message.publish_time,
                message.sequence,
                bytes(message.data),
            )
            for schema, channel, message in NonSeekingReader(handle).iter_messages()
        ]


def _ours(message: RawMessage) -> tuple[Any, ...]:
    channel = message.channel
    assert channel is not None
    return (
        message.topic,
        channel.channel_id,
        message.message_encoding,
        dict(channel.metadata),
        message.schema_name,
        message.schema_encoding,
        message.schema_data,
        message.log_time_ns,
        message.publish_time_ns,
        message.sequence,
        bytes(message.data),
    )


def test_every_cdr_layout_reads_as_the_reference(shared_data: Path) -> None:
    compared = 0
    for path in _suite(shared_data, "cdr"):
        with open_recording(path) as rec:
            found = [_ours(m) for m in rec.messages()]
        assert found == _reference(path), path.name
        compared += len(found)
    assert compared == 154 * 1 + 74 * 1 + 154 * 10  # OneMessage, OneSchemaless, TenMessages


def test_summary_complete_files_are_read_through_their_summary(shared_data: Path) -> None:
    indexed = scanned = 0
    for path in _suite(shared_data, "cdr"):
        tags = set(path.stem.split("-")[1:])
        source = McapSource(path)
        try:
            if _summary_complete(path):
                assert source.indexed, path.name
                assert source.copies_chunks, path.name
                indexed += 1
            elif "ch" in tags:
                assert not source.indexed, path.name
                scanned += 1
        finally:
            source.close()
    assert indexed == 3 * 8 and scanned > 150


def test_info_describes_all_832_files(shared_data: Path) -> None:
    for half in ("cdr", "official"):
        for path in _suite(shared_data, half):
            text = describe(path)
            assert "duration" in text and "frames     none:" in text, path.name
            if "Message" in path.parent.name:
                assert "no depth stream (no RGB-D)" in text
            else:
                assert "holds no messages" in text
            records = {"OneAttachment": "1 attachment, 0", "OneMetadata": "0 attachment, 1"}
            if path.parent.name in records:
                assert f"records    {records[path.parent.name]} metadata" in text, path.name


def test_info_through_the_cli_on_a_toy_encoded_file(shared_data: Path) -> None:
    path = shared_data / "mcap-conformance" / "official" / "TenMessages" / "TenMessages.mcap"
    done = subprocess.run(
        [sys.executable, "-m", "peoplepose", "info", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "example" in done.stdout and "no depth stream" in done.stdout


def _fields(record: dict[str, Any]) -> dict[str, Any]:
    return dict(record["fields"])


def _expected(path: Path) -> dict[str, Any]:
    """The records the suite expects, as our reader exposes them."""
    records = json.loads(path.with_suffix(".json").read_text())["records"]
    schemas: dict[int, tuple[str, str, bytes]] = {}
    channels: dict[int, tuple[str, str, dict[str, str], int]] = {}
    messages: list[tuple[Any, ...]] = []
    attachments, metadata = [], []
    for record in records:
        kind, fields = record["type"], _fields(record)
        if kind == "Schema":
            data = bytes(int(b) for b in fields["data"])
            schemas[int(fields["id"])] = (fields["name"], fields["encoding"], data)
        elif kind == "Channel":
            channels[int(fields["id"])] = (
                fields["topic"],
                fields["message_encoding"],
                fields["metadata"],
                int(fields["schema_id"]),
            )
        elif kind == "Message":
            messages.append(
                (
                    int(fields["channel_id"]),
                    int(fields["log_time"]),
                    int(fields["publish_time"]),
                    int(fields["sequence"]),
                    bytes(int(b) for b in fields["data"]),
                )
            )
        elif kind == "Attachment":
            attachments.append(
                (
                    fields["name"],
                    int(fields["log_time"]),
                    int(fields["create_time"]),
                    fields["media_type"],
                    bytes(int(b) for b in fields["data"]),
                )
            )
        elif kind == "Metadata":
            metadata.append((fields["name"], fields["metadata"]))
    messages.sort(key=lambda m: m[1])  # stable: the file order among equal log times
    return {
        "schemas": schemas,
        "channels": channels,
        "messages": messages,
        "attachments": attachments,
        "metadata": metadata,
    }


def _exposed(path: Path) -> dict[str, Any]:
    """The records our reader exposes: channels, their schemas, messages, file records."""
    with open_recording(path) as rec:
        stored = rec.stored_channels()
        schemas = {
            c.schema_id: (c.schema_name, c.schema_encoding, c.schema_data)
            for c in stored
            if c.schema_id
        }
        channels = {
            c.channel_id: (c.topic, c.message_encoding, dict(c.metadata), c.schema_id)
            for c in stored
        }
        messages = []
        for m in rec.messages():
            assert m.channel is not None
            row = (m.channel.channel_id, m.log_time_ns, m.publish_time_ns, m.sequence)
            messages.append((*row, bytes(m.data)))
        records = rec.file_records()
    attachments, metadata = [], []
    with path.open("rb") as handle:
        for index in records.attachments:
            handle.seek(index.offset + 9)
            found = Attachment.read(ReadDataStream(io.BytesIO(handle.read(index.length - 9))))
            attachments.append(
                (found.name, found.log_time, found.create_time, found.media_type, found.data)
            )
        for index in records.metadata:
            handle.seek(index.offset + 9)
            meta = Metadata.read(ReadDataStream(io.BytesIO(handle.read(index.length - 9))))
            metadata.append((meta.name, meta.metadata))
    return {
        "schemas": schemas,
        "channels": channels,
        "messages": messages,
        "attachments": attachments,
        "metadata": metadata,
    }


@pytest.mark.parametrize("content", ["OneMessage", "OneAttachment", "OneMetadata", "TenMessages"])
def test_official_files_expose_the_expected_records(shared_data: Path, content: str) -> None:
    files = [p for p in _suite(shared_data, "official") if p.parent.name == content]
    assert files
    for path in files:
        assert _exposed(path) == _expected(path), path.name
