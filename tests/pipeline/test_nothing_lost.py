"""A run's output MCAP keeps every input channel as it is: its schema (or none), its metadata,
its message encoding and its messages' sequence numbers, on every write path (chunks copied as
stored, or messages one by one: unchunked, unindexed, overlapping chunks, two channels on a
topic), and the input's metadata and attachments whether the summary indexes them or not."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import NonSeekingReader, SeekingReader, make_reader
from mcap.writer import IndexType, Writer

from peoplepose.commands.info import describe
from peoplepose.io.recording import open_recording
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

SETTINGS = RunSettings(detectors=("multimask",))
STRING = ("std_msgs/msg/String", "ros2msg", b"string data")
INT32 = ("std_msgs/msg/Int32", "ros2msg", b"int32 data")
Stored = tuple[Any, ...]


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("lost")
    return write_recording(folder / "lab.mcap", frames=6, width=160, height=120)


def write_input(
    src: Path,
    out: Path,
    *,
    shared_topic: bool = True,
    by_topic: bool = False,
    extra: Callable[[Writer], None] | None = None,
    **options: Any,
) -> Path:
    """``src``'s messages written again by mcap's Writer (``options``), each channel with
    metadata and each message with a sequence number of its own; ``shared_topic`` adds the
    topic /chatter on two channels of two schemas, plus a JSON channel and a schemaless one;
    ``by_topic`` writes one topic after another (chunks then overlap in time)."""
    with src.open("rb") as handle:
        stored = list(make_reader(handle).iter_messages())
    first = stored[0][2].log_time
    with out.open("wb") as sink:
        writer = Writer(sink, **options)
        writer.start(profile="ros2", library="test")
        if extra is not None:
            extra(writer)
        rows: list[tuple[int, int, int, bytes]] = []  # log time, channel, sequence, data
        ids: dict[int, int] = {}
        for schema, channel, message in stored:
            assert schema is not None
            if channel.id not in ids:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                metadata = {"origin": channel.topic, "qos": "reliable"}
                ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, sid, metadata
                )
            rows.append((message.log_time, ids[channel.id], 1000 + len(rows), message.data))
        if shared_topic:
            words = writer.register_channel(
                "/chatter", "cdr", writer.register_schema(*STRING), {"kind": "words"}
            )
            counts = writer.register_channel(
                "/chatter", "cdr", writer.register_schema(*INT32), {"kind": "counts"}
            )
            notes = writer.register_channel(
                "/notes", "json", writer.register_schema("Note", "jsonschema", b"{}")
            )
            raw = writer.register_channel("/raw", "flatbuffer-ish", 0, {"x": "y"})
            for i in range(50):
                at = first + i * 33_333_333
                rows.append((at + 1, words, 7 + i, b"\x00\x01\x00\x00\x03\x00\x00\x00hi\x00"))
                rows.append((at + 2, counts, 70 + i, b"\x00\x01\x00\x00" + bytes([i, 0, 0, 0])))
                rows.append((at + 3, notes, i, b'{"n": %d}' % i))
                rows.append((at + 4, raw, 5 * i, bytes([i])))
        rows.sort(key=lambda row: (row[1], row[0]) if by_topic else row[0])
        for log_time, channel_id, sequence, data in rows:
            writer.add_message(channel_id, log_time, data, log_time - 5, sequence)
        writer.finish()
    return out


def stored(path: Path, inputs_only: bool = True, seeking: bool = False) -> list[Stored]:
    """Every message with its channel and schema, sorted, as NonSeekingReader gives it (the
    channel records of the data section), or with ``seeking`` as SeekingReader gives it (the
    summary's)."""
    reader = SeekingReader if seeking else NonSeekingReader
    with path.open("rb") as handle:
        found = [
            (
                channel.topic,
                channel.message_encoding,
                sorted(channel.metadata.items()),
                (schema.name, schema.encoding, schema.data) if schema else None,
                message.log_time,
                message.publish_time,
                message.sequence,
                message.data,
            )
            for schema, channel, message in reader(handle).iter_messages()
        ]
    return sorted(m for m in found if not (inputs_only and m[0].startswith("/people/")))


def assert_kept(out: Path, source: Path) -> None:
    """The output's input messages, read either way, are the input's."""
    before = stored(source)
    assert stored(out) == before
    assert stored(out, seeking=True) == before


def run_one(path: Path, out: Path) -> Path:
    result = run([path], out, SETTINGS, jobs=1, report=False)
    assert not result.failures
    return out / f"{path.stem}.mcap"


LAYOUTS: dict[str, dict[str, Any]] = {
    "chunks copied": {"shared_topic": False},
    "two channels on a topic": {},
    "unchunked": {"use_chunking": False},
    "no chunk index": {"index_types": IndexType.MESSAGE},
    "no message index": {"index_types": IndexType.CHUNK},
    "overlapping chunks": {"by_topic": True, "chunk_size": 20_000},
    "no channels in the summary": {"repeat_channels": False, "repeat_schemas": False},
}


@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_every_channel_keeps_its_schema_metadata_and_sequences(
    synthetic: Path, tmp_path: Path, layout: str
) -> None:
    source = write_input(synthetic, tmp_path / "in.mcap", **LAYOUTS[layout])
    before = stored(source)
    assert len({m[6] for m in before}) > 20  # sequence numbers, not all 0
    out = run_one(source, tmp_path / "out")
    assert_kept(out, source)
    assert stored(out, inputs_only=False) != before  # the people were added


def test_sliced_runs_keep_them_too(synthetic: Path, tmp_path: Path) -> None:
    source = write_input(synthetic, tmp_path / "in.mcap", use_chunking=False)
    result = run([source], tmp_path / "out", SETTINGS, jobs=1, report=False, slice_frames=2)
    assert not result.failures
    assert_kept(tmp_path / "out" / "in.mcap", source)


def test_messages_of_a_shared_topic_keep_their_own_channel(synthetic: Path, tmp_path: Path) -> None:
    source = write_input(synthetic, tmp_path / "in.mcap")
    with open_recording(source) as rec:
        chatter = [m for m in rec.messages() if m.topic == "/chatter"]
        shared = [c for c in rec.stored_channels() if c.topic == "/chatter"]
    assert [c.schema_name for c in shared] == [STRING[0], INT32[0]]
    assert len(chatter) == 100
    for message in chatter:
        assert message.channel is not None
        kind = message.channel.metadata["kind"]
        assert message.schema_name == (STRING[0] if kind == "words" else INT32[0])
        assert message.schema_data == (STRING[2] if kind == "words" else INT32[2])
    text = describe(source)
    row = next(line.split() for line in text.splitlines() if line.startswith("/chatter "))
    span_s = (49 * 33_333_333 + 1) / 1e9  # both channels at 30 Hz, 1 ns apart
    assert row[4] == "100" and row[5] == f"{99 / span_s:.2f}"
    assert f"/chatter #{shared[1].channel_id}: {INT32[0]} (cdr), 50 messages" in text


def _unindexed_records(writer: Writer) -> None:
    writer.add_metadata("robot", {"name": "maggie"})
    writer.add_attachment(5, 7, "calibration.yaml", "application/yaml", b"k: [525]\n")


def _file_records(path: Path) -> tuple[list[Any], list[Any]]:
    with path.open("rb") as handle:
        reader = NonSeekingReader(handle)
        metadata = [(m.name, m.metadata) for m in reader.iter_metadata()]
    with path.open("rb") as handle:
        attachments = [
            (a.name, a.media_type, a.log_time, a.create_time, a.data)
            for a in NonSeekingReader(handle).iter_attachments()
        ]
    return metadata, attachments


@pytest.mark.parametrize("summary", ["indexes nothing", "no summary"])
def test_unindexed_metadata_and_attachments_are_copied(
    synthetic: Path, tmp_path: Path, summary: str
) -> None:
    options: dict[str, Any] = {"index_types": IndexType.CHUNK | IndexType.MESSAGE}
    if summary == "no summary":
        options = {
            "use_statistics": False,
            "repeat_channels": False,
            "repeat_schemas": False,
            "use_summary_offsets": False,
            "index_types": IndexType.NONE,
        }
    source = write_input(
        synthetic, tmp_path / "in.mcap", shared_topic=False, extra=_unindexed_records, **options
    )
    with source.open("rb") as handle:
        found = make_reader(handle).get_summary()
    assert found is None or not (found.metadata_indexes or found.attachment_indexes)
    expected = _file_records(source)
    assert expected[0] and expected[1]
    out = run_one(source, tmp_path / "out")
    assert _file_records(out) == expected
    assert_kept(out, source)
