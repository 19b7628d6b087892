"""Small RGB-D bags written with rosbags (ROS 1, ROS 2 sqlite3 and mcap) read back as Frames."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2

from peoplepose.errors import DecodeError
from peoplepose.io.msgs import Encoding, typestore
from peoplepose.io.recording import open_recording

FRAMES = 4
SIZE = (24, 32)
PERIOD = 100_000_000
RNG = np.random.default_rng(7)
RGB = RNG.integers(0, 256, (FRAMES, *SIZE, 3), dtype=np.uint8)
MM = RNG.integers(0, 4000, (FRAMES, *SIZE)).astype(np.uint16)


def messages(encoding: Encoding, variant: str, info_size: tuple[int, int] = SIZE) -> list[Any]:
    """(topic, typename, time, message) for a few RGB-D frames."""
    t = typestore(encoding).types
    out = []
    for i in range(FRAMES):
        stamp = 5 * 10**9 + i * PERIOD
        time = t["builtin_interfaces/msg/Time"](sec=stamp // 10**9, nanosec=stamp % 10**9)
        hdr = {"stamp": time, "frame_id": "cam"}
        if encoding is Encoding.ROS1:
            hdr["seq"] = i
        header = t["std_msgs/msg/Header"](**hdr)
        h, w = SIZE
        if variant == "compressed":
            jpeg = cv2.imencode(".png", RGB[i][:, :, ::-1])[1].reshape(-1)
            rgb = t["sensor_msgs/msg/CompressedImage"](header=header, format="png", data=jpeg)
            rgb_type = "sensor_msgs/msg/CompressedImage"
        else:
            pixels = RGB[i][:, :, ::-1] if variant == "bgr8" else RGB[i]
            rgb = t["sensor_msgs/msg/Image"](
                header=header,
                height=h,
                width=w,
                encoding=variant,
                is_bigendian=0,
                step=w * 3,
                data=np.ascontiguousarray(pixels).reshape(-1),
            )
            rgb_type = "sensor_msgs/msg/Image"
        depth = t["sensor_msgs/msg/Image"](
            header=header,
            height=h,
            width=w,
            encoding="16UC1",
            is_bigendian=0,
            step=w * 2,
            data=MM[i].reshape(-1).view(np.uint8),
        )
        k = np.array([50.0, 0, 15.5, 0, 50.0, 11.5, 0, 0, 1])
        fields = {"D": np.zeros(5), "K": k, "R": np.eye(3).ravel(), "P": np.zeros(12)}
        if encoding is Encoding.CDR:
            fields = {name.lower(): value for name, value in fields.items()}
        roi = t["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        info = t["sensor_msgs/msg/CameraInfo"](
            header=header,
            height=info_size[0],
            width=info_size[1],
            distortion_model="plumb_bob",
            binning_x=0,
            binning_y=0,
            roi=roi,
            **fields,
        )
        log = stamp + 3_000_000
        out += [
            ("/cam/rgb/image", rgb_type, log, rgb),
            ("/cam/depth/image_raw", "sensor_msgs/msg/Image", log + 1000, depth),
            ("/cam/depth/camera_info", "sensor_msgs/msg/CameraInfo", log + 2000, info),
        ]
    return out


def write_bag(path: Path, kind: str, variant: str, info_size: tuple[int, int] = SIZE) -> Path:
    encoding = Encoding.ROS1 if kind == "ros1" else Encoding.CDR
    store = typestore(encoding)
    items = messages(encoding, variant, info_size)
    if kind == "ros1":
        writer: Any = Writer1(path)
    else:
        plugin = StoragePlugin.MCAP if kind == "ros2-mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=9, storage_plugin=plugin)
    with writer:
        conns: dict[str, Any] = {}
        for topic, typename, time, msg in items:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, typename, typestore=store)
            if kind == "ros1":
                data = store.serialize_ros1(msg, typename)
            else:
                data = store.serialize_cdr(msg, typename)
            writer.write(conns[topic], time, data)
    return path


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
