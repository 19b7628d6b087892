"""``verify`` passes a faithful output and names each field an output breaks, one at a time.

The input is a real MCAP (mcap's Writer: chunked, metadata records and attachments, indexed
and not, channel metadata, nonzero sequence numbers); the outputs are copies of it written
with mcap's Writer plus a /people/* channel, each with exactly one thing broken.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from bagmaker import write_bag
from mcap.reader import NonSeekingReader
from mcap.records import Channel, Message, Schema
from mcap.writer import CompressionType, IndexType, Writer

from peoplepose.cli import main
from peoplepose.commands.verify import MAX_LISTED, verify
from peoplepose.errors import RecordingError
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording

DEPTH = "/camera/depth/image_raw"
PEOPLE = "/people/multimask"
Edited = tuple[Schema, Channel, Message] | None
Edit = Callable[[Schema, Channel, Message], Edited]


def _keep(schema: Schema, channel: Channel, message: Message) -> tuple[Schema, Channel, Message]:
    return schema, channel, message


def _records(writer: Writer, *, attachment: bool = True, value: str = "maggie") -> None:
    writer.add_metadata("robot", {"name": value, "site": "uc3m"})
    if attachment:
        writer.add_attachment(5, 7, "calibration.yaml", "application/yaml", b"fx: 525\n")
    writer.add_attachment(9, 9, "map.pgm", "image/x-portable-graymap", b"P5 1 1 255 \x00")


def write_copy(
    src: Path,
    out: Path,
    edit: Edit = _keep,
    records: Callable[[Writer], None] = _records,
    people: int = -1,
    extra: bool = False,
    **writer_args: Any,
) -> Path:
    """``src``'s messages written again by mcap's Writer (in file order, each through ``edit``;
    None drops it) after ``records(writer)``, plus ``people`` messages on a /people/* channel
    (-1: one per depth frame, 0: no such channel) and, with ``extra``, a channel of another
    name."""
    with src.open("rb") as handle:
        stored = list(NonSeekingReader(handle).iter_messages(log_time_order=False))
    frames = sum(1 for _, channel, _ in stored if channel.topic == DEPTH)
    with out.open("wb") as sink:
        writer = Writer(sink, chunk_size=20_000, **writer_args)
        writer.start(profile="ros2", library="test")
        records(writer)
        schemas: dict[tuple[str, str, bytes], int] = {}
        channels: dict[tuple[object, ...], int] = {}
        for schema, channel, message in stored:
            assert schema is not None
            edited = edit(schema, channel, message)
            if edited is None:
                continue
            schema, channel, message = edited
            skey = (schema.name, schema.encoding, schema.data)
            if skey not in schemas:
                schemas[skey] = writer.register_schema(*skey)
            ckey = (channel.topic, channel.message_encoding, tuple(channel.metadata.items()), skey)
            if ckey not in channels:
                channels[ckey] = writer.register_channel(
                    channel.topic, channel.message_encoding, schemas[skey], channel.metadata
                )
            writer.add_message(
                channels[ckey],
                message.log_time,
                message.data,
                message.publish_time,
                message.sequence,
            )
        if people:
            schema_id = writer.register_schema("people_msgs/msg/PeoplePoseList", "ros2msg", b"")
            people_id = writer.register_channel(PEOPLE, "cdr", schema_id)
            for i in range(frames if people < 0 else people):
                writer.add_message(people_id, i, b"\x00\x01\x00\x00", i, i)
            if extra:
                writer.add_message(writer.register_channel("/debug", "cdr", schema_id), 1, b"", 1)
        writer.finish()
    return out


def _numbered() -> Edit:
    """Give messages channel metadata, sequence numbers from 101 up per topic and a publish
    time of their own."""
    counts: dict[str, int] = {}

    def edit(schema: Schema, channel: Channel, message: Message) -> Edited:
        counts[channel.topic] = counts.get(channel.topic, 100) + 1
        labelled = dataclasses.replace(channel, metadata={"frame": "camera", "of": channel.topic})
        moved = dataclasses.replace(
            message, sequence=counts[channel.topic], publish_time=message.log_time - 7
        )
        return schema, labelled, moved

    return edit


@pytest.fixture(scope="module")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A chunked lz4 MCAP with file records (its metadata record not indexed), channel
    metadata, nonzero sequence numbers and publish times apart from log times."""
    folder = tmp_path_factory.mktemp("verify")
    plain = write_recording(folder / "plain.mcap", frames=5, seed=2, width=32, height=24)
    return write_copy(
        plain,
        folder / "robot.mcap",
        _numbered(),
        people=0,
        compression=CompressionType.LZ4,
        index_types=IndexType.ALL & ~IndexType.METADATA,
    )


@pytest.fixture(scope="module")
def faithful(source: Path) -> Path:
    return write_copy(source, source.with_name("faithful.mcap"))


def test_a_faithful_output_passes(source: Path, faithful: Path) -> None:
    with source.open("rb") as handle:
        reader = NonSeekingReader(handle)
        sequences = {m.sequence for _, _, m in reader.iter_messages()}
    assert min(sequences) > 100
    assert verify(source, faithful) == []
    assert main(["verify", str(source), str(faithful)]) == 0


def _on_depth(
    change: Callable[[Schema, Channel, Message], tuple[Schema, Channel, Message]],
) -> Edit:
    def edit(schema: Schema, channel: Channel, message: Message) -> Edited:
        if channel.topic != DEPTH:
            return schema, channel, message
        return change(schema, channel, message)

    return edit


def _first_depth(change: Callable[[Message], Message | None]) -> Edit:
    done: list[bool] = []

    def edit(schema: Schema, channel: Channel, message: Message) -> Edited:
        if channel.topic != DEPTH or done:
            return schema, channel, message
        done.append(True)
        changed = change(message)
        return None if changed is None else (schema, channel, changed)

    return edit


def _channel(**fields: Any) -> Edit:
    return _on_depth(lambda s, c, m: (s, dataclasses.replace(c, **fields), m))


def _schema(**fields: Any) -> Edit:
    return _on_depth(lambda s, c, m: (dataclasses.replace(s, **fields), c, m))


def _flipped(data: bytes) -> bytes:
    return data[:10] + bytes([data[10] ^ 1]) + data[11:]


BROKEN: dict[str, tuple[dict[str, Any], str]] = {
    "channel topic": (
        {"edit": _channel(topic="/camera/depth/image")},
        f"{DEPTH} at .*: topic '{DEPTH}' in the input, '/camera/depth/image' in the output",
    ),
    "message encoding": (
        {"edit": _channel(message_encoding="json")},
        "message encoding 'cdr' in the input, 'json' in the output",
    ),
    "channel metadata": (
        {"edit": _channel(metadata={"frame": "camera"})},
        "channel metadata {'frame': 'camera', 'of': .*} in the input, {'frame': 'camera'} in",
    ),
    "schema name": (
        {"edit": _schema(name="sensor_msgs/msg/CompressedImage")},
        "schema name 'sensor_msgs/msg/Image' in the input, 'sensor_msgs/msg/CompressedImage'",
    ),
    "schema encoding": (
        {"edit": _schema(encoding="ros2idl")},
        "schema encoding 'ros2msg' in the input, 'ros2idl' in the output",
    ),
    "schema data": (
        {"edit": _schema(data=b"uint8[] data\n")},
        f"{DEPTH} at .*: schema data differs",
    ),
    "sequence": (
        {"edit": _first_depth(lambda m: dataclasses.replace(m, sequence=0))},
        r"sequence \d+ in the input, 0 in the output$",
    ),
    "log time": (
        {"edit": _first_depth(lambda m: dataclasses.replace(m, log_time=m.log_time + 1))},
        r"log time (\d+) in the input, (?!\1)\d+ in the output$",
    ),
    "publish time": (
        {"edit": _first_depth(lambda m: dataclasses.replace(m, publish_time=m.log_time))},
        r"publish time \d+ in the input, \d+ in the output$",
    ),
    "bytes": (
        {"edit": _first_depth(lambda m: dataclasses.replace(m, data=_flipped(m.data)))},
        f"{DEPTH} at \\d+: bytes differ$",
    ),
    "a missing message": (
        {"edit": _first_depth(lambda m: None)},
        f"{DEPTH} at \\d+: missing from the output$",
    ),
    "a missing attachment": (
        {"records": lambda writer: _records(writer, attachment=False)},
        "attachment 'calibration.yaml': missing from the output",
    ),
    "an altered metadata record": (
        {"records": lambda writer: _records(writer, value="ana")},
        "metadata record 'robot' altered: name 'maggie' in the input, 'ana' in the output",
    ),
    "an extra channel": ({"extra": True}, "/debug: a channel the input does not have"),
    "a people channel short of a frame": (
        {"people": 4},
        f"{PEOPLE} has 4 messages for 5 depth frames",
    ),
    "no people channel": ({"people": 0}, "no /people/\\* channels in the output"),
}


@pytest.mark.parametrize("broken", BROKEN)
def test_verify_names_each_field_an_output_breaks(
    source: Path, tmp_path: Path, broken: str, capsys: pytest.CaptureFixture[str]
) -> None:
    arguments, expected = BROKEN[broken]
    output = write_copy(source, tmp_path / "broken.mcap", **arguments)
    problems = verify(source, output)
    assert any(re.search(expected, problem) for problem in problems), problems
    assert len(problems) <= 3, problems
    capsys.readouterr()
    assert main(["verify", str(source), str(output)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == f"{output}: {len(problems)} problem(s)"


def test_many_problems_stay_bounded_and_are_counted(source: Path, tmp_path: Path) -> None:
    def scrambled(schema: Schema, channel: Channel, message: Message) -> Edited:
        renamed = dataclasses.replace(channel, topic=f"/t{message.log_time}{channel.topic}")
        return schema, renamed, message

    output = write_copy(source, tmp_path / "scrambled.mcap", scrambled)
    problems = verify(source, output)
    assert len(problems) == MAX_LISTED + 1
    assert re.fullmatch(r"\.\.\. \d+ more problems", problems[-1])
    renamed = f"{DEPTH} at \\d+: topic '{DEPTH}' in the input, '/t\\d+{DEPTH}' in the output"
    assert any(re.fullmatch(renamed + r" \(and 4 more\)", p) for p in problems), problems


def test_a_run_output_of_a_chunked_input_passes(source: Path, tmp_path: Path) -> None:
    indexed = write_copy(
        source, tmp_path / "indexed.mcap", people=0, compression=CompressionType.ZSTD
    )
    result = run(
        [indexed], tmp_path / "out", RunSettings(detectors=("multimask",)), quiet=True, jobs=1
    )
    assert not result.failures
    output = tmp_path / "out" / "indexed.mcap"
    assert verify(indexed, output) == []
    assert verify(source, output) == []  # the same messages and records


@pytest.mark.parametrize("kind", ["ros1", "ros2-sqlite3"])
def test_a_bag_input_is_compared_by_what_a_bag_has(kind: str, tmp_path: Path) -> None:
    bag = write_bag(tmp_path / f"in_{kind.replace('-', '_')}", kind)
    settings = RunSettings(detectors=("multimask",))
    result = run([bag], tmp_path / "out", settings, quiet=True, jobs=1)
    assert not result.failures
    (output,) = (r.mcap for r in result.outputs.values())
    assert verify(bag, output) == []
    depth = "/cam/depth/image_raw"
    wire = "ros1" if kind == "ros1" else "cdr"

    def retyped(schema: Schema, channel: Channel, message: Message) -> Edited:
        if channel.topic != depth:
            return schema, channel, message
        return dataclasses.replace(schema, name="sensor_msgs/CompressedImage"), channel, message

    def recoded(schema: Schema, channel: Channel, message: Message) -> Edited:
        if channel.topic != depth:
            return schema, channel, message
        return schema, dataclasses.replace(channel, message_encoding="json"), message

    copied = {"records": lambda writer: None, "people": 0}
    renamed = verify(bag, write_copy(output, tmp_path / "retyped.mcap", retyped, **copied))
    assert len(renamed) == 1 and f"{depth} at " in renamed[0], renamed
    assert (
        "schema name " in renamed[0] and "'sensor_msgs/CompressedImage' in the output" in renamed[0]
    )
    recoded_problems = verify(bag, write_copy(output, tmp_path / "json.mcap", recoded, **copied))
    assert recoded_problems == [
        p for p in recoded_problems if f"message encoding '{wire}' in the input, 'json'" in p
    ]
    assert len(recoded_problems) == 1


def test_an_unreadable_output_is_one_line_naming_it(source: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(source.read_bytes()[:-100])
    with pytest.raises(RecordingError, match="cannot read the output") as caught:
        verify(source, cut)
    assert str(cut) in str(caught.value) and "\n" not in str(caught.value)
