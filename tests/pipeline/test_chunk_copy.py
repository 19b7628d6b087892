"""A run copies an MCAP input's chunks as stored, and writes what the message-by-message copy
writes for the same messages."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import IndexType, Writer
from mcaptools import Message, messages, rewritten

from peoplepose.io.recording import open_recording
from peoplepose.pipeline.detect import detect_slice
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

SETTINGS = RunSettings(detectors=("multimask", "ppm"))


def without_people(found: list[Message]) -> list[Message]:
    """The messages that are not this package's people lists, annotations and scenes."""
    return [m for m in found if not m[0].startswith(("/people/multimask", "/people/ppm"))]


def chunk_records(path: Path) -> list[bytes]:
    """The bytes of every chunk record of an MCAP file."""
    data = path.read_bytes()
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    return [
        data[c.chunk_start_offset : c.chunk_start_offset + c.chunk_length]
        for c in summary.chunk_indexes
    ]


def overlapping_copy(source: Path, out: Path) -> Path:
    """The same messages with the last frame's moved to the front: chunk times overlap."""
    with source.open("rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None
        found = [(c.topic, c.schema_id, m) for _, c, m in reader.iter_messages()]
    last = found[-1][2].log_time
    order = [f for f in found if f[2].log_time == last] + [
        f for f in found if f[2].log_time != last
    ]
    with out.open("wb") as handle:
        writer = Writer(handle, chunk_size=50_000)
        writer.start(profile="ros2", library="test")
        ids: dict[str, int] = {}
        schemas: dict[int, int] = {}
        for topic, schema_id, message in order:
            if schema_id not in schemas:
                schema = summary.schemas[schema_id]
                schemas[schema_id] = writer.register_schema(
                    schema.name, schema.encoding, schema.data
                )
            if topic not in ids:
                ids[topic] = writer.register_channel(topic, "cdr", schemas[schema_id])
            writer.add_message(ids[topic], message.log_time, message.data, message.publish_time)
        writer.finish()  # type: ignore[no-untyped-call]
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("copy")
    return write_recording(
        folder / "rec.mcap", scene="lab", frames=20, seed=5, width=160, height=120
    )


def test_the_inputs_chunks_are_in_the_output_byte_for_byte(recording: Path, tmp_path: Path) -> None:
    with open_recording(recording) as opened:
        assert opened.copies_chunks
    part = detect_slice(recording, "rec", SETTINGS, tmp_path)
    assert part.mcap is not None
    copied = chunk_records(part.mcap)
    assert len(chunk_records(recording)) >= 2
    assert all(chunk in copied for chunk in chunk_records(recording))
    with recording.open("rb") as a, part.mcap.open("rb") as b:
        before, after = make_reader(a).get_summary(), make_reader(b).get_summary()
    assert before is not None and after is not None and after.statistics is not None
    for cid, channel in before.channels.items():
        assert after.channels[cid].topic == channel.topic
    found = messages(part.mcap)
    assert after.statistics.message_count == len(found)
    assert without_people(found) == messages(recording)


def test_chunk_copy_writes_what_the_message_copy_writes(recording: Path, tmp_path: Path) -> None:
    shuffled = overlapping_copy(recording, tmp_path / "shuffled.mcap")
    with open_recording(shuffled) as opened:
        assert not opened.copies_chunks
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    by_chunk = detect_slice(recording, "rec", SETTINGS, tmp_path / "a")
    by_message = detect_slice(shuffled, "rec", SETTINGS, tmp_path / "b")
    assert by_chunk.mcap is not None and by_message.mcap is not None
    assert messages(by_chunk.mcap) == messages(by_message.mcap)
    assert len(messages(by_chunk.mcap)) == 5 * 20 + 6 * 20


def test_a_schema_repeated_per_topic_keeps_each_id(recording: Path, tmp_path: Path) -> None:
    """Inputs that register an equal schema once per topic: every copied channel still finds
    its own schema id in the output."""
    per_topic = rewritten(recording, tmp_path / "per_topic.mcap")
    with open_recording(per_topic) as opened:
        assert opened.copies_chunks
    part = detect_slice(per_topic, "rec", SETTINGS, tmp_path)
    assert part.mcap is not None
    with part.mcap.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    assert all(c.schema_id in summary.schemas for c in summary.channels.values())
    assert without_people(messages(part.mcap)) == messages(per_topic)


def test_chunks_without_message_indexes_are_counted(recording: Path, tmp_path: Path) -> None:
    bare = rewritten(recording, tmp_path / "bare.mcap", index_types=IndexType.CHUNK)
    part = detect_slice(bare, "rec", SETTINGS, tmp_path)
    assert part.mcap is not None
    with part.mcap.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None and summary.statistics is not None
    found = messages(part.mcap)
    assert without_people(found) == messages(bare)
    assert summary.statistics.message_count == len(found) == 5 * 20 + 6 * 20
    by_channel = summary.statistics.channel_message_counts.items()
    counts = {summary.channels[c].topic: n for c, n in by_channel}
    assert counts == dict.fromkeys({m[0] for m in found}, 20)
