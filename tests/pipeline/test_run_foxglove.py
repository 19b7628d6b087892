"""`run` over Foxglove SDK recordings (written with ``foxglove-sdk``, protobuf and JSON): the same
people as from the sensor_msgs recording of the same frames, foxglove.ImageAnnotations in the
images' encoding with each image's timestamp, people lists in CDR, and nothing lost."""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import foxglove.messages
import numpy as np
import pyarrow.parquet as pq
import pytest
from foxglovemaker import FRAME_ID, write_foxglove, write_foxglove_frames
from google.protobuf.json_format import MessageToDict
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

from peoplepose.cli import main
from peoplepose.commands.verify import verify
from peoplepose.io.recording import open_recording
from peoplepose.jobs.runner import RunResult, run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth import write_recording
from peoplepose.synth.render import SynthFrame, render_frames

FRAMES, WIDTH, HEIGHT = 4, 320, 240
METHODS = ("ppm", "tabletop")
DELAY_NS = 4_000_000  # the Foxglove twins log each message this long after its timestamp
STEMS = ("ros", "fox_protobuf", "fox_json")


@pytest.fixture(scope="module")
def rendered() -> list[SynthFrame]:
    return list(render_frames("lab", FRAMES, 0, 30.0, WIDTH, HEIGHT))


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory, rendered: list[SynthFrame]) -> RunResult:
    """One run over the sensor_msgs recording and its protobuf and JSON Foxglove twins."""
    folder = tmp_path_factory.mktemp("foxglove")
    ros = write_recording(folder / "ros.mcap", "lab", FRAMES, 0, 30.0, WIDTH, HEIGHT)
    twins = [
        write_foxglove(
            folder / f"fox_{encoding}.mcap", rendered, encoding, labels=True, log_delay_ns=DELAY_NS
        )
        for encoding in ("protobuf", "json")
    ]
    done = run([ros, *twins], folder / "out", RunSettings(detectors=METHODS), jobs=1, quiet=True)
    assert done.failures == {} and set(done.outputs) == set(STEMS)
    return done


def messages(path: Path, topic: str, factories: list[Any] | None = None) -> list[Any]:
    """(schema, channel, message, decoded or None) of one topic, read by mcap's reader."""
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=factories or [])
        if factories:
            return list(reader.iter_decoded_messages(topics=[topic]))
        return [(*found, None) for found in reader.iter_messages(topics=[topic])]


def test_foxglove_recordings_give_the_people_of_the_sensor_msgs_recording(
    result: RunResult, rendered: list[SynthFrame]
) -> None:
    tables = {
        stem: pq.read_table(result.outputs[stem].tables["detections"]).drop(["recording"])
        for stem in STEMS
    }
    assert tables["fox_protobuf"].equals(tables["ros"]) and tables["fox_json"].equals(tables["ros"])
    detections = tables["fox_protobuf"].to_pylist()
    truth = rendered[0].positions
    found = [
        d
        for d in detections
        if d["frame_index"] == 0
        and np.min(np.linalg.norm(truth - [d["x"], d["y"], d["z"]], axis=1)) < 0.5
    ]
    assert {d["method"] for d in found} == set(METHODS)  # a person is found by each method
    frames = pq.read_table(result.outputs["fox_protobuf"].tables["frames"]).to_pylist()
    assert sum(row["tp"] for row in frames) > 0  # scored against the Foxglove label images


def _circles(decoded: Any) -> list[tuple[float, float]]:
    return [(c.position.x, c.position.y) for c in decoded.circles]


def test_protobuf_annotations_decode_as_foxglove_image_annotations(
    result: RunResult, rendered: list[SynthFrame]
) -> None:
    out = result.outputs["fox_protobuf"].mcap
    sdk_schema = foxglove.messages.ImageAnnotations.get_schema()
    sdk = Schema(id=1, name=sdk_schema.name, encoding=sdk_schema.encoding, data=sdk_schema.data)
    decode_as_sdk = ProtobufDecoders().decoder_for("protobuf", sdk)
    assert decode_as_sdk is not None
    drawn = 0
    for method in METHODS:
        topic = f"/people/{method}/annotations"
        found = messages(out, topic, [ProtobufDecoders()])
        ros = messages(result.outputs["ros"].mcap, topic, [Ros2Decoders()])
        assert len(found) == len(ros) == FRAMES
        for (schema, channel, message, decoded), frame, ros_note in zip(
            found, rendered, ros, strict=True
        ):
            assert (schema.name, schema.encoding) == ("foxglove.ImageAnnotations", "protobuf")
            assert channel.message_encoding == "protobuf"
            as_sdk = MessageToDict(decode_as_sdk(message.data))
            assert as_sdk == MessageToDict(decoded) and "timestamp" in as_sdk  # as the SDK reads
            stamp = decoded.timestamp.seconds * 10**9 + decoded.timestamp.nanos
            assert stamp == frame.stamp_ns and message.log_time == frame.stamp_ns + DELAY_NS
            parts = [*decoded.circles, *decoded.points, *decoded.texts]
            assert all(p.timestamp == decoded.timestamp for p in parts)
            drawn += len(parts)
            assert len(decoded.points) == len(decoded.texts) == len(decoded.circles)
            assert _circles(decoded) == _circles(ros_note[3])  # the shapes drawn over ROS images
    assert drawn > 0


def test_json_annotations_carry_the_image_timestamps(
    result: RunResult, rendered: list[SynthFrame]
) -> None:
    out = result.outputs["fox_json"].mcap
    ros = result.outputs["ros"].mcap
    for method in METHODS:
        topic = f"/people/{method}/annotations"
        found = messages(out, topic)
        ros_found = messages(ros, topic, [Ros2Decoders()])
        assert [m.log_time for _, _, m, _ in found] == [f.stamp_ns + DELAY_NS for f in rendered]
        for (schema, channel, message, _), frame, ros_note in zip(
            found, rendered, ros_found, strict=True
        ):
            assert (schema.name, schema.encoding) == ("foxglove.ImageAnnotations", "jsonschema")
            assert channel.message_encoding == "json"
            assert json.loads(schema.data)["title"] == "foxglove.ImageAnnotations"
            fields = json.loads(message.data)
            sec, nsec = divmod(frame.stamp_ns, 10**9)
            assert fields["timestamp"] == {"sec": sec, "nsec": nsec}
            circles = [(c["position"]["x"], c["position"]["y"]) for c in fields["circles"]]
            assert circles == _circles(ros_note[3])
            assert all(c["timestamp"] == fields["timestamp"] for c in fields["circles"])


@pytest.mark.parametrize("stem", ["fox_protobuf", "fox_json"])
def test_people_lists_are_cdr_with_the_images_frame_and_stamp(
    result: RunResult, rendered: list[SynthFrame], stem: str
) -> None:
    out = result.outputs[stem].mcap
    with out.open("rb") as handle:
        assert make_reader(handle).get_header().profile == ""  # not every channel is CDR
    for method in METHODS:
        lists = messages(out, f"/people/{method}", [Ros2Decoders()])
        assert [channel.message_encoding for _, channel, _, _ in lists] == ["cdr"] * FRAMES
        stamps = [msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec for _, _, _, msg in lists]
        assert stamps == [frame.stamp_ns for frame in rendered]
        assert {msg.header.frame_id for _, _, _, msg in lists} == {FRAME_ID}


@pytest.mark.parametrize("stem", ["fox_protobuf", "fox_json"])
def test_every_foxglove_message_is_in_the_output_unchanged(
    result: RunResult, stem: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = result.outputs[stem].mcap
    source = out.parent.parent / f"{stem}.mcap"
    assert verify(source, out) == []
    assert main(["verify", str(source), str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"{out}: OK"
    by_topic: dict[str, int] = defaultdict(int)
    with out.open("rb") as handle:
        for _, channel, _ in make_reader(handle).iter_messages():
            by_topic[channel.topic] += 1
    encoding = stem.split("_")[1]
    with source.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    assert {c.message_encoding for c in summary.channels.values()} == {encoding}
    assert all(by_topic[c.topic] == FRAMES for c in summary.channels.values())


def test_real_kinect_frames_as_a_foxglove_recording_give_the_same_run(
    uc3m_depth_mcap: Path, tmp_path: Path
) -> None:
    """The UC3M frames (real Kinect depth, labelled people) as foxglove.RawImage protobuf: the
    same frames and the same detections as their sensor_msgs import."""
    with open_recording(uc3m_depth_mcap) as recording:
        frames = list(recording.frames())
    twin = write_foxglove_frames(tmp_path / "uc3m_fox.mcap", frames)
    with open_recording(twin) as recording:
        again = list(recording.frames())
    assert len(again) == len(frames) > 10
    for frame, source in zip(again, frames, strict=True):
        assert np.array_equal(frame.depth, source.depth, equal_nan=True)
        assert (frame.rgb is None) == (source.rgb is None) and frame.camera == source.camera
        assert (frame.labels is None) == (source.labels is None)
    settings = RunSettings(detectors=("ppm",), scene=False)
    done = run([uc3m_depth_mcap, twin], tmp_path / "out", settings, jobs=1, quiet=True)
    assert done.failures == {}
    tables = [
        pq.read_table(outputs.tables["detections"]).drop(["recording"])
        for outputs in done.outputs.values()
    ]
    assert tables[0].num_rows > 0 and tables[0].equals(tables[1])
    assert verify(twin, done.outputs["uc3m_fox"].mcap) == []


def test_a_run_in_slices_joins_the_foxglove_parts_alike(
    result: RunResult, rendered: list[SynthFrame], tmp_path: Path
) -> None:
    source = result.outputs["fox_protobuf"].mcap.parent.parent / "fox_protobuf.mcap"
    settings = RunSettings(detectors=METHODS)
    sliced = run([source], tmp_path / "out", settings, jobs=1, quiet=True, slice_frames=2)
    assert sliced.failures == {}
    out = sliced.outputs["fox_protobuf"].mcap
    assert verify(source, out) == []
    with out.open("rb") as handle:
        assert make_reader(handle).get_header().profile == ""
    whole = result.outputs["fox_protobuf"].mcap
    for method in METHODS:
        topic = f"/people/{method}/annotations"
        assert [m.data for _, _, m, _ in messages(out, topic)] == [
            m.data for _, _, m, _ in messages(whole, topic)
        ]
