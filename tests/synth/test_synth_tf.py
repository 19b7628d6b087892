"""Synthetic recordings with the camera's pose on /tf_static: read back, it is the rig's floor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from peoplepose.cli import main
from peoplepose.detectors.ground import ground_plane
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording
from peoplepose.synth.families import scene_source

SMALL = {"width": 160, "height": 120}


@pytest.mark.parametrize(("scene", "seed"), [("groups", 4), ("hall", 7), ("lab", 0)])
def test_the_tf_floor_of_a_synthetic_recording_is_the_rigs(
    scene: str, seed: int, tmp_path: Path
) -> None:
    path = write_recording(tmp_path / "tf.mcap", scene, frames=2, seed=seed, tf=True, **SMALL)
    camera = scene_source(scene).layout(seed).camera
    rotation, _ = camera.world_to_camera()
    with open_recording(path) as rec:
        frames = list(rec.frames())
        assert [s.role for s in rec.streams if s.topic == "/tf_static"] == ["tf_static"]
    for frame in frames:
        assert frame.tf_floor is not None and frame.tf_floor.base_frame == "base_footprint"
        np.testing.assert_allclose(frame.tf_floor.normal, rotation[:, 2], atol=1e-12)
        assert frame.tf_floor.offset_m == pytest.approx(camera.height_m, abs=1e-12)
        fitted = ground_plane(frame)  # the rendered floor lies where the tf says
        assert fitted is not None
        assert fitted.camera_height_m == pytest.approx(camera.height_m, abs=0.03)
        assert np.dot(fitted.normal, frame.tf_floor.normal) > np.cos(np.radians(1))


def test_the_tf_static_message_chains_base_footprint_camera_link_optical(tmp_path: Path) -> None:
    path = tmp_path / "tf.mcap"
    assert main(["synth", str(path), "--scene", "office", "--frames", "1", "--tf"]) == 0
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        found = [
            (channel.topic, msg)
            for _, channel, _, msg in reader.iter_decoded_messages(topics=["/tf_static"])
        ]
    assert len(found) == 1
    links = [(t.header.frame_id, t.child_frame_id) for t in found[0][1].transforms]
    assert links == [
        ("base_footprint", "camera_link"),
        ("camera_link", "camera_depth_optical_frame"),
    ]


def test_without_tf_the_recording_is_unchanged(tmp_path: Path) -> None:
    plain = write_recording(tmp_path / "a.mcap", "wall", frames=2, seed=1, **SMALL)
    off = write_recording(tmp_path / "b.mcap", "wall", frames=2, seed=1, tf=False, **SMALL)
    on = write_recording(tmp_path / "c.mcap", "wall", frames=2, seed=1, tf=True, **SMALL)
    assert plain.read_bytes() == off.read_bytes() != on.read_bytes()
    with open_recording(plain) as rec:
        assert all(f.tf_floor is None for f in rec.frames())
