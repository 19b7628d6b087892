"""Write a synthetic scene as an MCAP recording (ROS 2 CDR) with its exact ground truth."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from peoplepose.frame import CameraModel
from peoplepose.io.mcapout import AtomicMcapWriter
from peoplepose.io.msgs import PEOPLE_POSE_LIST, Encoding, serialize, serialize_pose_list, typestore
from peoplepose.synth.render import SynthFrame, render_frames

FRAME_ID = "camera_depth_optical_frame"
RGB_TOPIC = "/camera/rgb/image_raw"
DEPTH_TOPIC = "/camera/depth/image_raw"
INFO_TOPIC = "/camera/depth/camera_info"
MASK_TOPIC = "/camera/user_mask"
TRUTH_TOPIC = "/people/ground_truth"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"


def _header(stamp_ns: int) -> Any:
    types = typestore(Encoding.CDR).types
    stamp = types["builtin_interfaces/msg/Time"](
        sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
    )
    return types["std_msgs/msg/Header"](stamp=stamp, frame_id=FRAME_ID)


def image_message(array: npt.NDArray[Any], encoding: str, stamp_ns: int) -> bytes:
    """A serialised sensor_msgs/msg/Image of a C-contiguous little-endian array."""
    data = np.ascontiguousarray(array)
    message = typestore(Encoding.CDR).types[IMAGE](
        header=_header(stamp_ns),
        height=data.shape[0],
        width=data.shape[1],
        encoding=encoding,
        is_bigendian=0,
        step=data.strides[0],
        data=data.reshape(-1).view(np.uint8),
    )
    return serialize(message, IMAGE, Encoding.CDR)


def camera_info_message(camera: CameraModel, stamp_ns: int) -> bytes:
    """A serialised sensor_msgs/msg/CameraInfo of a distortion-free pinhole camera."""
    types = typestore(Encoding.CDR).types
    fx, fy, cx, cy = camera.fx, camera.fy, camera.cx, camera.cy
    message = types[CAMERA_INFO](
        header=_header(stamp_ns),
        height=camera.height,
        width=camera.width,
        distortion_model="plumb_bob",
        d=np.zeros(5),
        k=np.array([fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]),
        r=np.eye(3).reshape(-1),
        p=np.array([fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0]),
        binning_x=0,
        binning_y=0,
        roi=types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        ),
    )
    return serialize(message, CAMERA_INFO, Encoding.CDR)


def _write_frame(writer: AtomicMcapWriter, channels: dict[str, int], frame: SynthFrame) -> None:
    stamp = frame.stamp_ns
    payloads = (
        (INFO_TOPIC, camera_info_message(frame.camera, stamp)),
        (RGB_TOPIC, image_message(frame.rgb, "rgb8", stamp)),
        (DEPTH_TOPIC, image_message(frame.depth_mm.astype("<u2"), "16UC1", stamp)),
        (MASK_TOPIC, image_message(frame.labels, "mono8", stamp)),
        (TRUTH_TOPIC, serialize_pose_list(frame.ground_truth(FRAME_ID), Encoding.CDR)),
    )
    for topic, data in payloads:
        writer.write(channels[topic], stamp, data, sequence=frame.index)


def write_recording(
    out: str | Path,
    scene: str = "lab",
    frames: int = 60,
    seed: int = 0,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
) -> Path:
    """Render a scene preset into an MCAP file at ``out`` (same seed, same bytes)."""
    path = Path(out)
    rendered = render_frames(scene, frames, seed, fps, width, height)
    first = next(rendered)
    with AtomicMcapWriter(path, Encoding.CDR) as writer:
        channels = {
            INFO_TOPIC: writer.typed_channel(INFO_TOPIC, CAMERA_INFO),
            RGB_TOPIC: writer.typed_channel(RGB_TOPIC, IMAGE),
            DEPTH_TOPIC: writer.typed_channel(DEPTH_TOPIC, IMAGE),
            MASK_TOPIC: writer.typed_channel(MASK_TOPIC, IMAGE),
            TRUTH_TOPIC: writer.typed_channel(TRUTH_TOPIC, PEOPLE_POSE_LIST),
        }
        _write_frame(writer, channels, first)
        for frame in rendered:
            _write_frame(writer, channels, frame)
    return path
