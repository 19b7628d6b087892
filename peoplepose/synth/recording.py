"""Write a synthetic scene as an MCAP recording (ROS 2 CDR) with its exact ground truth."""

from __future__ import annotations

from pathlib import Path

from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding
from peoplepose.io.messages.people import serialize_pose_list
from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.synth.render import SynthFrame, render_frames

FRAME_ID = "camera_depth_optical_frame"
RGB_TOPIC = "/camera/rgb/image_raw"
DEPTH_TOPIC = "/camera/depth/image_raw"
INFO_TOPIC = "/camera/depth/camera_info"
MASK_TOPIC = "/camera/user_mask"
TRUTH_TOPIC = "/people/ground_truth"


def _write_frame(writer: AtomicMcapWriter, channels: dict[str, int], frame: SynthFrame) -> None:
    stamp = frame.stamp_ns
    payloads = (
        (INFO_TOPIC, camera_info_message(pinhole_info(frame.camera), stamp, FRAME_ID)),
        (RGB_TOPIC, image_message(frame.rgb, "rgb8", stamp, FRAME_ID)),
        (DEPTH_TOPIC, image_message(frame.depth_mm.astype("<u2"), "16UC1", stamp, FRAME_ID)),
        (MASK_TOPIC, image_message(frame.labels, "mono8", stamp, FRAME_ID)),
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
