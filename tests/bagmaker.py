"""Small RGB-D bags written with rosbags (ROS 1, ROS 2 sqlite3 and ROS 2 mcap), for tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2

from peoplepose.io.messages.definitions import Encoding, typestore

FRAMES = 4
SIZE = (24, 32)
PERIOD = 100_000_000
RNG = np.random.default_rng(7)
RGB = RNG.integers(0, 256, (FRAMES, *SIZE, 3), dtype=np.uint8)
MM = RNG.integers(0, 4000, (FRAMES, *SIZE)).astype(np.uint16)


def messages(
    encoding: Encoding, variant: str, info_size: tuple[int, int] = SIZE, frames: int = FRAMES
) -> list[Any]:
    """(topic, typename, time, message) for a few RGB-D frames."""
    t = typestore(encoding).types
    out = []
    for i in range(frames):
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


def write_bag(
    path: Path,
    kind: str,
    variant: str = "rgb8",
    info_size: tuple[int, int] = SIZE,
    frames: int = FRAMES,
    lz4: bool = False,
    items: list[Any] | None = None,
) -> Path:
    """A bag of ``kind`` (ros1, ros2-sqlite3, ros2-mcap) with ``frames`` RGB-D frames
    (at most FRAMES), or with ``items`` from ``messages``; ``lz4`` compresses a ROS 1 bag's
    chunks."""
    encoding = Encoding.ROS1 if kind == "ros1" else Encoding.CDR
    store = typestore(encoding)
    items = messages(encoding, variant, info_size, frames) if items is None else items
    if kind == "ros1":
        writer: Any = Writer1(path)
        if lz4:
            writer.set_compression(Writer1.CompressionFormat.LZ4)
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
