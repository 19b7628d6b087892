"""`run` over ROS 1 bags and ROS 2 bag folders: outputs in the input's own wire format."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from bagmaker import FRAMES, write_bag
from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory as Ros1Decoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders

from peoplepose.commands.verify import verify
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings

METHODS = ("ppm", "tabletop")


@pytest.mark.parametrize(
    ("kind", "profile", "schema"),
    [
        ("ros1", "ros1", "people_msgs/PeoplePoseList"),
        ("ros2-sqlite3", "ros2", "people_msgs/msg/PeoplePoseList"),
        ("ros2-mcap", "ros2", "people_msgs/msg/PeoplePoseList"),
    ],
)
def test_run_writes_people_in_the_wire_format_of_the_input(
    tmp_path: Path, kind: str, profile: str, schema: str
) -> None:
    bag = write_bag(tmp_path / f"in_{kind.replace('-', '_')}", kind, "rgb8")
    result = run([bag], tmp_path / "out", RunSettings(detectors=METHODS), jobs=1, quiet=True)
    assert result.failures == {}
    out = next(iter(result.outputs.values())).mcap
    assert verify(bag, out) == []
    factories = [Ros1Decoders()] if profile == "ros1" else [Ros2Decoders()]
    lists: Counter[str] = Counter()
    notes: Counter[str] = Counter()
    topics = [f"/people/{m}" for m in METHODS] + [f"/people/{m}/annotations" for m in METHODS]
    with out.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=factories)
        assert reader.get_header().profile == profile
        for schema_, channel, _, decoded in reader.iter_decoded_messages(topics=topics):
            assert schema_ is not None
            if channel.topic.endswith("/annotations"):
                assert schema_.name == schema.replace("people_msgs", "foxglove_msgs").replace(
                    "PeoplePoseList", "ImageAnnotations"
                )
                assert len(decoded.texts) == len(decoded.circles)
                notes[channel.topic.split("/")[2]] += 1
                continue
            assert schema_.name == schema
            assert decoded.method == channel.topic.rsplit("/", 1)[1]
            lists[decoded.method] += 1
    assert lists == dict.fromkeys(METHODS, FRAMES)
    assert notes == dict.fromkeys(METHODS, FRAMES)
