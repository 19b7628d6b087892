"""The ``/people/<method>/scene`` channels: Foxglove SceneUpdate (ROS 2) and MarkerArray (ROS 1),
one entity per person of every frame, in the depth image's frame and stamp."""

from __future__ import annotations

import hashlib
import re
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
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.scene import SCENE_UPDATE, deserialize_scene, scene_update_definition
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.pipeline.scene import DEFAULT_HEIGHT_M, DIAMETER_M, bodies, scene_bytes
from peoplepose.synth import write_recording

METHODS = ("multimask", "ppm", "fusion")
SIZE = {"width": 160, "height": 120}
DEPTH_TOPIC = "/camera/depth/image_raw"
# sha256 of generateRosMsgMergedSchema(foxgloveMessageSchemas.SceneUpdate, {rosVersion: 2})
# from `npm pack @foxglove/schemas@2.1.0` (package sha256 c6d2746e...042fcbf0)
SCENE_UPDATE_SHA256 = "75a219da1633613672a5be944432cdda1fda7c8dfcf6a2611e7ee754524918c9"
SCENE_PARTS = [
    "foxglove_msgs/SceneEntityDeletion",
    "foxglove_msgs/SceneEntity",
    "foxglove_msgs/KeyValuePair",
    "foxglove_msgs/ArrowPrimitive",
    "geometry_msgs/Pose",
    "geometry_msgs/Point",
    "geometry_msgs/Quaternion",
    "foxglove_msgs/Color",
    "foxglove_msgs/CubePrimitive",
    "geometry_msgs/Vector3",
    "foxglove_msgs/SpherePrimitive",
    "foxglove_msgs/CylinderPrimitive",
    "foxglove_msgs/LinePrimitive",
    "foxglove_msgs/TriangleListPrimitive",
    "foxglove_msgs/TextPrimitive",
    "foxglove_msgs/ModelPrimitive",
]


# the paper's ppm finds nobody in these small lab frames, so some frames have nobody (its
# border_width, a default, takes the cupboard cut by the image side for a person in every one)
PAPER_PPM = "[detectors.ppm]\ncut_walls = false\nborder_width = false\nside_on_width_m = 0.0\n"


def run_cli(inputs: list[Path], out: Path, methods: tuple[str, ...], *extra: str) -> None:
    config = out.with_name(f"{out.name}_paper_ppm.toml")
    config.write_text(PAPER_PPM)
    args = ["run", *map(str, inputs), "--out", str(out), "--jobs", "1", "--quiet"]
    args += ["--config", str(config)]
    assert main([*args, "--detectors", ",".join(methods), *extra]) == 0


def by_log_time(path: Path, factory: Any) -> dict[str, dict[int, tuple[Any, Any]]]:
    """topic -> log time -> (schema, decoded message), for every channel of an MCAP."""
    found: dict[str, dict[int, tuple[Any, Any]]] = defaultdict(dict)
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[factory])
        for schema, channel, record, message in reader.iter_decoded_messages():
            assert record.log_time not in found[channel.topic]
            found[channel.topic][record.log_time] = (schema, message)
    return found


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a decoded time: mcap_ros2's (sec, nanosec) or mcap_ros1's (secs, nsecs)."""
    if hasattr(stamp, "nanosec"):
        return int(stamp.sec) * 10**9 + int(stamp.nanosec)
    return int(stamp.secs) * 10**9 + int(stamp.nsecs)


def height_of(pose: Any) -> float:
    attributes = dict(zip(pose.attributes_names, pose.attributes_values, strict=True))
    return float(attributes["height_m"]) if "height_m" in attributes else DEFAULT_HEIGHT_M


def track_of(pose: Any) -> str | None:
    attributes = dict(zip(pose.attributes_names, pose.attributes_values, strict=True))
    return attributes.get("track_id")


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("scene_in")
    return write_recording(folder / "lab.mcap", scene="lab", frames=16, seed=7, **SIZE)


@pytest.fixture(scope="module")
def ros2_out(recording: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("scene_out")
    run_cli([recording], out, METHODS)
    return out / "lab.mcap"


def test_the_schema_is_the_current_foxglove_definition(ros2_out: Path) -> None:
    text = scene_update_definition()
    assert hashlib.sha256(text.encode()).hexdigest() == SCENE_UPDATE_SHA256
    assert text.startswith("# foxglove_msgs/msg/SceneUpdate\n")
    assert re.findall(r"^MSG: (\S+)$", text, flags=re.MULTILINE) == SCENE_PARTS
    with ros2_out.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    scenes = [c for c in summary.channels.values() if c.topic.endswith("/scene")]
    assert sorted(c.topic for c in scenes) == sorted(f"/people/{m}/scene" for m in METHODS)
    for channel in scenes:
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == "cdr"
        assert (schema.name, schema.encoding, schema.data) == (
            SCENE_UPDATE,
            "ros2msg",
            text.encode(),
        )


def test_one_entity_per_person_of_every_frame_in_the_depth_frame(
    recording: Path, ros2_out: Path
) -> None:
    messages = by_log_time(ros2_out, Ros2Decoders())
    depth = messages[DEPTH_TOPIC]
    assert len(depth) == 16
    people_seen = empty_frames = 0
    tracked: set[str] = set()
    for method in METHODS:
        lists, scenes = messages[f"/people/{method}"], messages[f"/people/{method}/scene"]
        assert sorted(scenes) == sorted(lists) == sorted(depth)
        for log_time, (_, update) in scenes.items():
            people = lists[log_time][1]
            image = depth[log_time][1]
            stamp = stamp_ns(image.header.stamp)
            assert [(d.type, stamp_ns(d.timestamp)) for d in update.deletions] == [(1, stamp)]
            assert len(update.entities) == len(people.poses)
            people_seen += len(people.poses)
            empty_frames += not people.poses
            for index, (entity, pose) in enumerate(zip(update.entities, people.poses, strict=True)):
                assert entity.frame_id == image.header.frame_id
                assert stamp_ns(entity.timestamp) == stamp
                track = track_of(pose)
                assert entity.id == (f"track/{track}" if track else f"person/{index}")
                tracked.update({entity.id} if track else set())
                (cylinder,) = entity.cylinders
                where = pose.pose.position
                centre = cylinder.pose.position
                assert (centre.x, centre.y, centre.z) == (where.x, where.y, where.z)
                size = cylinder.size
                assert (size.x, size.y, size.z) == (DIAMETER_M, DIAMETER_M, height_of(pose))
                (text,) = entity.texts
                assert text.text.startswith(f"{method} {pose.confidence:.2f}")
                assert (f"track {track}" in text.text) == (track is not None)
                metadata = {pair.key: pair.value for pair in entity.metadata}
                assert metadata["method"] == method
                assert metadata.get("track_id") == track
    assert people_seen > 0 and empty_frames > 0
    assert tracked, "fusion's people carry track ids"


def test_no_scene_leaves_the_channels_out(recording: Path, tmp_path: Path) -> None:
    run_cli([recording], tmp_path, ("multimask",), "--no-scene")
    out = tmp_path / "lab.mcap"
    topics = set(by_log_time(out, Ros2Decoders()))
    assert {"/people/multimask", "/people/multimask/annotations"} <= topics
    assert not [t for t in topics if t.endswith("/scene")]
    assert verify(recording, out) == []


def test_verify_passes_with_the_scene_channels(recording: Path, ros2_out: Path) -> None:
    assert verify(recording, ros2_out) == []


def test_a_ros1_output_gets_marker_arrays(tmp_path: Path) -> None:
    bag = lab_ros1_bag(tmp_path / "lab.bag")
    run_cli([bag], tmp_path / "out", ("multimask", "ppm"))
    out = tmp_path / "out" / "lab.mcap"
    assert verify(bag, out) == []
    messages = by_log_time(out, Ros1Decoders())
    depth = messages["/xtion/depth/image_raw"]
    people_seen = 0
    for method in ("multimask", "ppm"):
        lists, scenes = messages[f"/people/{method}"], messages[f"/people/{method}/scene"]
        assert sorted(scenes) == sorted(lists) == sorted(depth)
        for log_time, (schema, array) in scenes.items():
            assert (schema.name, schema.encoding) == ("visualization_msgs/MarkerArray", "ros1msg")
            people, image = lists[log_time][1], depth[log_time][1]
            clear, *markers = array.markers
            assert clear.action == 3  # DELETEALL
            assert len(markers) == 2 * len(people.poses)
            people_seen += len(people.poses)
            for index, pose in enumerate(people.poses):
                cylinder, text = markers[2 * index : 2 * index + 2]
                assert (cylinder.type, text.type) == (3, 9)
                assert (cylinder.ns, cylinder.id) == (f"{method}/person", index)
                assert text.ns == f"{method}/person/text" and text.text.startswith(method)
                assert cylinder.scale.z == height_of(pose)
                for marker in (cylinder, text):
                    assert marker.header.frame_id == image.header.frame_id == "xtion_depth"
                    assert stamp_ns(marker.header.stamp) == stamp_ns(image.header.stamp)
    assert people_seen > 0


def test_a_measured_height_is_used_and_a_missing_one_is_the_default() -> None:
    people = PeoplePoseList(
        "hog",
        [
            PeoplePose((0.0, 0.1, 2.0), 0.8, attributes={"height_m": "1.62", "track_id": "7"}),
            PeoplePose((1.0, 0.0, 3.0), 0.4, attributes={"height_m": "nan"}),
        ],
        42,
        "cam",
    )
    tall, other = bodies(people)
    assert (tall.entity_id, tall.height_m, dict(tall.metadata)["height_from"]) == (
        "track/7",
        1.62,
        "attribute",
    )
    assert (other.entity_id, other.height_m, dict(other.metadata)["height_from"]) == (
        "person/1",
        DEFAULT_HEIGHT_M,
        "default",
    )
    assert tall.label_at[1] < tall.centre[1] - tall.height_m / 2  # above the head (-y is up)
    decoded = deserialize_scene(scene_bytes(people, Encoding.CDR), Encoding.CDR)
    assert [e.id for e in decoded.entities] == ["track/7", "person/1"]
