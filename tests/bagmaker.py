"""Small RGB-D bags written with rosbags (ROS 1, ROS 2 sqlite3 and ROS 2 mcap), for tests: random
pixels, or a synthetic lab with people in it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys.store import Typestore

from peoplepose.io.messages.definitions import Encoding, typestore
from peoplepose.synth import render_frames

FRAMES = 4
SIZE = (24, 32)
PERIOD = 100_000_000
RNG = np.random.default_rng(7)
RGB = RNG.integers(0, 256, (FRAMES, *SIZE, 3), dtype=np.uint8)
MM = RNG.integers(0, 4000, (FRAMES, *SIZE)).astype(np.uint16)
LAB_SIZE = {"width": 160, "height": 120}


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
    store: Typestore | None = None,
) -> Path:
    """A bag of ``kind`` (ros1, ros2-sqlite3, ros2-mcap) with ``frames`` RGB-D frames
    (at most FRAMES), or with ``items`` from ``messages`` (serialised with ``store``, default
    the encoding's typestore); ``lz4`` compresses a ROS 1 bag's chunks."""
    encoding = Encoding.ROS1 if kind == "ros1" else Encoding.CDR
    store = typestore(encoding) if store is None else store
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


def ros1_image(header: Any, encoding: str, pixels: np.ndarray[Any, Any]) -> Any:
    """A ROS 1 sensor_msgs/Image of ``pixels``."""
    data = np.ascontiguousarray(pixels).reshape(-1).view(np.uint8)
    height, width = pixels.shape[:2]
    return typestore(Encoding.ROS1).types["sensor_msgs/msg/Image"](
        header=header,
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=0,
        step=data.size // height,
        data=data,
    )


def lab_ros1_bag(path: Path, frames: int = 6) -> Path:
    """A ROS 1 bag of a synthetic lab (160x120): 16UC1 depth, a mono8 user mask and
    CameraInfo."""
    t = typestore(Encoding.ROS1).types
    items: list[Any] = []
    for i, frame in enumerate(render_frames("lab", frames, seed=2, **LAB_SIZE)):
        time = t["builtin_interfaces/msg/Time"](
            sec=frame.stamp_ns // 10**9, nanosec=frame.stamp_ns % 10**9
        )
        header = t["std_msgs/msg/Header"](seq=i, stamp=time, frame_id="xtion_depth")
        cam = frame.camera
        roi = t["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        info = t["sensor_msgs/msg/CameraInfo"](
            header=header,
            height=frame.depth_mm.shape[0],
            width=frame.depth_mm.shape[1],
            distortion_model="plumb_bob",
            D=np.zeros(5),
            K=np.array([cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1], float),
            R=np.eye(3).ravel(),
            P=np.zeros(12),
            binning_x=0,
            binning_y=0,
            roi=roi,
        )
        log = frame.stamp_ns + 1000
        depth = ros1_image(header, "16UC1", frame.depth_mm)
        mask = frame.labels
        items += [
            ("/xtion/depth/image_raw", "sensor_msgs/msg/Image", log, depth),
            (
                "/xtion/user_mask",
                "sensor_msgs/msg/Image",
                log + 1,
                ros1_image(header, "mono8", mask),
            ),
            ("/xtion/depth/camera_info", "sensor_msgs/msg/CameraInfo", log + 2, info),
        ]
    return write_bag(path, "ros1", items=items)
