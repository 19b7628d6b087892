"""The ``/people/<method>/annotations`` channels of a run: @foxglove/schemas 2.1.0's
ImageAnnotations in the input's wire format, one message per frame stamped with the frame's
image stamp (on the message and on every annotation), also where nobody was found, so that
Foxglove's synchronised mode pairs every image with its annotations."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import pytest
from bagmaker import lab_ros1_bag
from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

from peoplepose.cli import main
from peoplepose.commands.verify import verify
from peoplepose.io.messages.definitions import IMAGE_ANNOTATIONS, Encoding, pinned_definition
from peoplepose.synth import write_recording
from peoplepose.synth.recording import DEPTH_TOPIC, RGB_TOPIC

METHODS = ("multimask", "ppm")
SCHEMA = {
    Encoding.CDR: ("foxglove_msgs/msg/ImageAnnotations", "ros2msg"),
    Encoding.ROS1: ("foxglove_msgs/ImageAnnotations", "ros1msg"),
}


# the paper's ppm finds nobody in these small lab frames, so some frames have nobody drawn (its
# border_width, a default, takes the cupboard cut by the image side for a person in every one)
PAPER_PPM = "[detectors.ppm]\ncut_walls = false\nborder_width = false\nside_on_width_m = 0.0\n"


def run_cli(source: Path, out: Path) -> Path:
    config = source.with_name("paper_ppm.toml")
    config.write_text(PAPER_PPM)
    args = ["run", str(source), "--out", str(out), "--jobs", "1", "--quiet", "--no-scene"]
    assert main([*args, "--detectors", ",".join(METHODS), "--config", str(config)]) == 0
    return out / f"{source.stem}.mcap"


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a decoded time: mcap_ros2's (sec, nanosec) or mcap_ros1's (secs, nsecs)."""
    if hasattr(stamp, "nanosec"):
        return int(stamp.sec) * 10**9 + int(stamp.nanosec)
    return int(stamp.secs) * 10**9 + int(stamp.nsecs)


def decoded(path: Path, factory: Any) -> dict[str, list[tuple[Any, Any, Any]]]:
    """topic -> (schema, channel, decoded message) in log-time order, by mcap's own decoders."""
    found: dict[str, list[tuple[Any, Any, Any]]] = defaultdict(list)
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[factory])
        for schema, channel, _, message in reader.iter_decoded_messages(log_time_order=True):
            found[channel.topic].append((schema, channel, message))
    return found


def check_annotations(
    messages: dict[str, list[tuple[Any, Any, Any]]], images: list[str], encoding: Encoding
) -> tuple[int, int]:
    """Assert the annotation channels' schema and stamps against the image topics; return how
    many frames had somebody drawn, and how many had nobody."""
    drawn = empty = 0
    stamps = [stamp_ns(message.header.stamp) for _, _, message in messages[images[0]]]
    for topic in images[1:]:
        assert [stamp_ns(m.header.stamp) for _, _, m in messages[topic]] == stamps
    for method in METHODS:
        notes = messages[f"/people/{method}/annotations"]
        lists = messages[f"/people/{method}"]
        assert len(notes) == len(lists) == len(stamps) > 0
        for (schema, channel, note), (_, _, people), stamp in zip(
            notes, lists, stamps, strict=True
        ):
            assert (schema.name, schema.encoding) == SCHEMA[encoding]
            assert schema.data == pinned_definition(IMAGE_ANNOTATIONS, encoding).encode()
            assert channel.message_encoding == encoding.value
            assert stamp_ns(note.timestamp) == stamp == stamp_ns(people.header.stamp)
            shapes = [*note.circles, *note.points, *note.texts]
            assert [stamp_ns(shape.timestamp) for shape in shapes] == [stamp] * len(shapes)
            assert list(note.metadata) == []
            in_front = [p for p in people.poses if p.pose.position.z > 0]
            assert len(note.circles) == len(note.texts) == len(in_front)
            drawn += bool(shapes)
            empty += not people.poses
    return drawn, empty


@pytest.fixture(scope="module")
def ros2_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("annotations")
    source = write_recording(
        folder / "lab.mcap", scene="lab", frames=12, seed=7, width=160, height=120
    )
    return source, run_cli(source, folder / "out")


def test_a_ros2_run_stamps_every_frame_with_its_image_stamp(ros2_run: tuple[Path, Path]) -> None:
    _, out = ros2_run
    messages = decoded(out, Ros2Decoders())
    drawn, empty = check_annotations(messages, [RGB_TOPIC, DEPTH_TOPIC], Encoding.CDR)
    assert drawn > 0 and empty > 0


def test_verify_passes_on_the_run(ros2_run: tuple[Path, Path]) -> None:
    source, out = ros2_run
    assert verify(source, out) == []


def test_a_ros1_run_stamps_every_frame_with_its_image_stamp(tmp_path: Path) -> None:
    bag = lab_ros1_bag(tmp_path / "lab.bag", frames=8)
    out = run_cli(bag, tmp_path / "out")
    assert verify(bag, out) == []
    messages = decoded(out, Ros1Decoders())
    drawn, empty = check_annotations(messages, ["/xtion/depth/image_raw"], Encoding.ROS1)
    assert drawn > 0 and empty > 0
