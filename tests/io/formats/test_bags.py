"""Small RGB-D bags written with rosbags (ROS 1, ROS 2 sqlite3 and mcap) read back as Frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bagmaker import FRAMES, MM, PERIOD, RGB, write_bag

from peoplepose.errors import DecodeError
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.recording import open_recording


@pytest.mark.parametrize("kind", ["ros1", "ros2-sqlite3", "ros2-mcap"])
@pytest.mark.parametrize("variant", ["rgb8", "bgr8", "compressed"])
def test_generated_bags_read_back(tmp_path: Path, kind: str, variant: str) -> None:
    name = "rec.bag" if kind == "ros1" else "rec"
    path = write_bag(tmp_path / name, kind, variant)
    with open_recording(path) as rec:
        assert rec.encoding is (Encoding.ROS1 if kind == "ros1" else Encoding.CDR)
        assert {r: s.topic for r, s in rec.roles.items()} == {
            "rgb": "/cam/rgb/image",
            "depth": "/cam/depth/image_raw",
            "info": "/cam/depth/camera_info",
        }
        frames = list(rec.frames())
        sliced = list(rec.frames(frames[2].stamp_ns + 3_000_000 + 1000, None))
        raw = list(rec.messages())
    assert [f.index for f in frames] == list(range(FRAMES))
    assert [f.index for f in sliced] == [2, 3]
    assert len(raw) == 3 * FRAMES
    expected_schema = "ros1msg" if kind == "ros1" else "ros2msg"
    assert {m.schema_encoding for m in raw} == {expected_schema}
    assert all(m.schema_data for m in raw)
    for i, frame in enumerate(frames):
        assert frame.rgb is not None and frame.depth is not None
        assert np.array_equal(frame.rgb, RGB[i])
        expect = np.where(MM[i] > 0, MM[i] / 1000.0, np.nan).astype(np.float32)
        np.testing.assert_allclose(frame.depth, expect, rtol=1e-6)
        assert frame.stamp_ns == 5 * 10**9 + i * PERIOD and frame.frame_id == "cam"
        assert (frame.camera.fx, frame.camera.cx, frame.camera.width) == (50.0, 15.5, 32)


def test_camera_info_size_disagreeing_with_images(tmp_path: Path) -> None:
    path = write_bag(tmp_path / "bad.bag", "ros1", "rgb8", info_size=(480, 640))
    with (
        open_recording(path) as rec,
        pytest.raises(
            DecodeError, match=r"bad\.bag \[/cam/depth/camera_info\]: CameraInfo is 640x480"
        ),
    ):
        next(rec.frames())
