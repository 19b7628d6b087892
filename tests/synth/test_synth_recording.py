"""Synthetic MCAP recordings: determinism, contents, reading back, errors and the CLI."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from peoplepose.cli import main
from peoplepose.errors import ParameterError
from peoplepose.synth import SCENES, write_recording
from peoplepose.synth.recording import (
    DEPTH_TOPIC,
    INFO_TOPIC,
    MASK_TOPIC,
    RGB_TOPIC,
    TRUTH_TOPIC,
)

SMALL = {"width": 160, "height": 120}


@dataclass(frozen=True)
class Decoded:
    """One decoded message: its topic, log time and ROS 2 message object."""

    topic: str
    log_time_ns: int
    ros_msg: Any


def _messages(path: Path) -> list[tuple[str, int, bytes]]:
    with path.open("rb") as handle:
        return [
            (channel.topic, message.log_time, bytes(message.data))
            for _, channel, message in make_reader(handle).iter_messages()
        ]


def read_ros2_messages(path: Path, topics: list[str] | None = None) -> Iterator[Decoded]:
    """Decoded ROS 2 messages through mcap_ros2's decoder (its ``reader`` module is deprecated)."""
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
            yield Decoded(channel.topic, message.log_time, decoded)


def test_same_seed_gives_identical_bytes_and_another_seed_differs(tmp_path: Path) -> None:
    a = write_recording(tmp_path / "a.mcap", "crowd", frames=3, seed=4, **SMALL)
    b = write_recording(tmp_path / "b.mcap", "crowd", frames=3, seed=4, **SMALL)
    c = write_recording(tmp_path / "c.mcap", "crowd", frames=3, seed=5, **SMALL)
    assert _messages(a) == _messages(b)
    assert a.read_bytes() == b.read_bytes()
    images_a = [m for m in _messages(a) if m[0] == RGB_TOPIC]
    images_c = [m for m in _messages(c) if m[0] == RGB_TOPIC]
    assert all(x[2] != y[2] for x, y in zip(images_a, images_c, strict=True))


def test_recording_reads_back_with_mcap_ros2(tmp_path: Path) -> None:
    out = write_recording(tmp_path / "lab.mcap", "lab", frames=4, seed=0, fps=10.0, **SMALL)
    counts: Counter[str] = Counter()
    stamps: dict[int, set[str]] = {}
    for item in read_ros2_messages(out):
        msg, topic = item.ros_msg, item.topic
        counts[topic] += 1
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert stamp == item.log_time_ns
        stamps.setdefault(stamp, set()).add(topic)
        if topic == RGB_TOPIC:
            assert (msg.encoding, msg.height, msg.width, msg.step) == ("rgb8", 120, 160, 480)
        elif topic == DEPTH_TOPIC:
            assert (msg.encoding, msg.step) == ("16UC1", 320)
            depth = np.frombuffer(bytes(msg.data), "<u2")
            assert 0 < np.count_nonzero(depth) < depth.size
        elif topic == MASK_TOPIC:
            assert msg.encoding == "mono8"
        elif topic == INFO_TOPIC:
            assert list(msg.k) == pytest.approx([131.25, 0, 79.5, 0, 131.25, 59.5, 0, 0, 1])
        elif topic == TRUTH_TOPIC:
            assert msg.method == "ground_truth"
            for pose in msg.poses:
                attrs = dict(zip(pose.attributes_names, pose.attributes_values, strict=True))
                assert {"person_id", "height_m", "visible_fraction"} <= attrs.keys()
                assert 1.1 <= float(attrs["height_m"]) <= 2.0
                assert pose.pose.position.z > 0.5
    assert set(counts.values()) == {4}
    assert len(counts) == 5
    assert all(len(topics) == 5 for topics in stamps.values())
    assert sorted(stamps)[1] - sorted(stamps)[0] == 100_000_000


def test_recording_reads_back_through_open_recording(tmp_path: Path) -> None:
    from peoplepose import open_recording

    out = write_recording(tmp_path / "crowd.mcap", "crowd", frames=3, seed=1, **SMALL)
    with open_recording(out) as recording:
        frames = list(recording.frames())
    assert len(frames) == 3
    for frame in frames:
        assert frame.rgb is not None and frame.depth is not None and frame.labels is not None
        assert frame.rgb.shape == (120, 160, 3)
        assert frame.camera.fx == pytest.approx(131.25)
        assert frame.ground_truth is not None
        ids = {int(p.attributes["person_id"]) for p in frame.ground_truth.poses}
        assert ids == set(np.unique(frame.labels)) - {0}


def test_empty_scene_has_no_labels_and_empty_truth(tmp_path: Path) -> None:
    out = write_recording(tmp_path / "empty.mcap", "empty", frames=2, seed=3, **SMALL)
    for item in read_ros2_messages(out, topics=[MASK_TOPIC, TRUTH_TOPIC]):
        if item.topic == MASK_TOPIC:
            assert not np.asarray(item.ros_msg.data).any()
        else:
            assert item.ros_msg.poses == []


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"scene": "kitchen"}, r"scene must be one of lab, living_room.*'kitchen'"),
        ({"frames": 0}, "frames must be an integer >= 1"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"fps": 0.0}, "fps must be a finite number > 0"),
        ({"fps": float("nan")}, "fps must be a finite number > 0"),
        ({"width": 8}, r"width must be an integer in 16\.\.4096"),
    ],
)
def test_bad_parameters_raise_parameter_error(
    tmp_path: Path, kwargs: dict[str, object], match: str
) -> None:
    with pytest.raises(ParameterError, match=match):
        write_recording(tmp_path / "bad.mcap", **kwargs)  # type: ignore[arg-type]
    assert not list(tmp_path.iterdir())


def test_cli_writes_a_crowd_recording_and_lists_scenes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "crowd.mcap"
    assert main(["synth", str(out), "--scene", "crowd", "--frames", "10"]) == 0
    assert sum(1 for _ in read_ros2_messages(out, topics=[DEPTH_TOPIC])) == 10
    assert main(["synth", "--list"]) == 0
    listed = capsys.readouterr().out
    for name, scene in SCENES.items():
        assert f"{name}" in listed and scene.description in listed
    assert main(["synth", str(tmp_path / "x.mcap"), "--scene", "nowhere"]) == 1
    assert "scene must be one of" in capsys.readouterr().err
