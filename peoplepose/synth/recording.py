"""Write a synthetic scene as an MCAP recording (ROS 2 CDR) with its exact ground truth.

With ``tf``, one ``/tf_static`` message (logged with the first frame) gives the camera's pose
as a robot would: ``base_footprint`` (REP 105: on the floor, x forward, z up) ->
``camera_link`` (the rig's height, pitch and roll) -> the optical frame of the images (REP 103).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding
from peoplepose.io.messages.people import serialize_pose_list
from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.messages.tf import TF_MESSAGE, Transform, serialize_tf
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.io.transforms import quaternion
from peoplepose.synth.families import scene_source
from peoplepose.synth.layout import CameraPose
from peoplepose.synth.render import SynthFrame, render_frames

FRAME_ID = "camera_depth_optical_frame"
BASE_FRAME = "base_footprint"
CAMERA_LINK = "camera_link"
TF_STATIC_TOPIC = "/tf_static"
WORLD_TO_BASE = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""The scene's world axes (x right, y forward, z up, floor at z = 0) in base_footprint's."""
LINK_TO_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""The optical frame's axes (x right, y down, z forward) in camera_link's (x forward, z up)."""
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


def camera_transforms(camera: CameraPose, stamp_ns: int) -> list[Transform]:
    """base_footprint -> camera_link -> the optical frame, for a camera at ``camera``'s pose."""
    rotation, translation = camera.world_to_camera()
    optical = WORLD_TO_BASE @ rotation.T  # the optical frame's pose in base_footprint
    centre = WORLD_TO_BASE @ (-rotation.T @ translation)
    link = optical @ LINK_TO_OPTICAL.T
    position = (float(centre[0]), float(centre[1]), float(centre[2]))
    return [
        Transform(BASE_FRAME, CAMERA_LINK, stamp_ns, position, quaternion(link)),
        Transform(CAMERA_LINK, FRAME_ID, stamp_ns, (0.0, 0.0, 0.0), quaternion(LINK_TO_OPTICAL)),
    ]


def write_recording(
    out: str | Path,
    scene: str = "lab",
    frames: int = 60,
    seed: int = 0,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    tf: bool = False,
) -> Path:
    """Render a scene preset or family into an MCAP file at ``out`` (same seed, same bytes);
    ``tf`` adds the camera's pose on ``/tf_static``."""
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
        if tf:
            camera = scene_source(scene).layout(seed).camera
            static = serialize_tf(camera_transforms(camera, first.stamp_ns), Encoding.CDR)
            tf_channel = writer.typed_channel(TF_STATIC_TOPIC, TF_MESSAGE)
            writer.write(tf_channel, first.stamp_ns, static)
        _write_frame(writer, channels, first)
        for frame in rendered:
            _write_frame(writer, channels, frame)
    return path
