"""Recordings with tf for tests: a synthetic office's depth and CameraInfo plus /tf_static and
/tf, written by the real tools (mcap_ros2 for MCAP, rosbags for ROS 1 and ROS 2 bags)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from bagmaker import write_bag
from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from peoplepose.io.messages.definitions import Encoding, schema_text
from peoplepose.io.messages.tf import Transform
from peoplepose.synth import render_frames
from peoplepose.synth.families import scene_source
from peoplepose.synth.render import SynthFrame

SCENE, SEED = "office", 3
SIZE = {"width": 160, "height": 120}
OPTICAL = "camera_depth_optical_frame"
DEPTH, INFO = "/camera/depth/image_raw", "/camera/depth/camera_info"
TF_TYPES = {"tf2": "tf2_msgs/msg/TFMessage", "tf": "tf/msg/tfMessage"}
Timed = tuple[int, list[Transform]]
"""A TFMessage's log time and its transforms."""


def office_frames(frames: int = 3) -> list[SynthFrame]:
    """The first frames of the test office (160x120)."""
    return list(render_frames(SCENE, frames, SEED, **SIZE))


def true_floor() -> tuple[np.ndarray[Any, Any], float]:
    """The office camera's floor (normal, offset) in its optical frame, from the rig."""
    camera = scene_source(SCENE).layout(SEED).camera
    rotation, _ = camera.world_to_camera()
    return rotation[:, 2], camera.height_m


def ros1_store() -> Typestore:
    """ROS 1 Noetic's types, with tf2_msgs/TFMessage and tf/tfMessage (it lacks both)."""
    store = get_typestore(Stores.ROS1_NOETIC)
    for name in TF_TYPES.values():
        store.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", name))
    return store


def _time(store: Typestore, stamp: int) -> Any:
    return store.types["builtin_interfaces/msg/Time"](sec=stamp // 10**9, nanosec=stamp % 10**9)


def _header(store: Typestore, stamp: int, frame_id: str, ros1: bool) -> Any:
    fields: dict[str, Any] = {"stamp": _time(store, stamp), "frame_id": frame_id}
    if ros1:
        fields["seq"] = 0
    return store.types["std_msgs/msg/Header"](**fields)


def _tf_message(store: Typestore, transforms: list[Transform], ros1: bool, typename: str) -> Any:
    t = store.types
    return t[typename](
        transforms=[
            t["geometry_msgs/msg/TransformStamped"](
                header=_header(store, x.stamp_ns, x.parent, ros1),
                child_frame_id=x.child,
                transform=t["geometry_msgs/msg/Transform"](
                    translation=t["geometry_msgs/msg/Vector3"](*x.translation),
                    rotation=t["geometry_msgs/msg/Quaternion"](*x.rotation),
                ),
            )
            for x in transforms
        ]
    )


def _frame_messages(store: Typestore, frame: SynthFrame, ros1: bool) -> list[tuple[str, str, Any]]:
    t = store.types
    header = _header(store, frame.stamp_ns, OPTICAL, ros1)
    pixels = frame.depth_mm.astype("<u2")
    depth = t["sensor_msgs/msg/Image"](
        header=header,
        height=pixels.shape[0],
        width=pixels.shape[1],
        encoding="16UC1",
        is_bigendian=0,
        step=pixels.shape[1] * 2,
        data=pixels.reshape(-1).view(np.uint8),
    )
    cam = frame.camera
    k = np.array([cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1], float)
    fields = {"D": np.zeros(5), "K": k, "R": np.eye(3).ravel(), "P": np.zeros(12)}
    if not ros1:
        fields = {name.lower(): value for name, value in fields.items()}
    roi = t["sensor_msgs/msg/RegionOfInterest"](
        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
    )
    info = t["sensor_msgs/msg/CameraInfo"](
        header=header,
        height=pixels.shape[0],
        width=pixels.shape[1],
        distortion_model="plumb_bob",
        binning_x=0,
        binning_y=0,
        roi=roi,
        **fields,
    )
    return [(DEPTH, "sensor_msgs/msg/Image", depth), (INFO, "sensor_msgs/msg/CameraInfo", info)]


def items(
    kind: str,
    frames: list[SynthFrame],
    static: list[Transform],
    dynamic: list[Timed],
    tf_type: str = "tf2",
) -> tuple[Typestore, list[tuple[str, str, int, Any]]]:
    """(topic, type, log time, message) of a recording of ``kind`` (mcap, ros1, ros2), in
    log-time order; the static transforms logged first, with the first frame."""
    ros1 = kind == "ros1"
    store = ros1_store() if ros1 else get_typestore(Stores.ROS2_HUMBLE)
    typename = TF_TYPES[tf_type]
    found: list[tuple[str, str, int, Any]] = []
    if static:
        message = _tf_message(store, static, ros1, typename)
        found.append(("/tf_static", typename, frames[0].stamp_ns, message))
    for log_time, transforms in dynamic:
        found.append(("/tf", typename, log_time, _tf_message(store, transforms, ros1, typename)))
    for frame in frames:
        for topic, msgtype, message in _frame_messages(store, frame, ros1):
            found.append((topic, msgtype, frame.stamp_ns + 1000, message))
    found.sort(key=lambda item: item[2])
    return store, found


def plain(value: Any) -> Any:
    """A rosbags message as mcap_ros2 writes it: dicts, lists, bytes for uint8 arrays."""
    if isinstance(value, np.ndarray):
        return value.tobytes() if value.dtype == np.uint8 else value.tolist()
    if isinstance(value, list):
        return [plain(v) for v in value]
    if hasattr(value, "__dataclass_fields__"):
        return {k: plain(getattr(value, k)) for k in value.__dataclass_fields__}
    return value


def write(
    path: Path,
    kind: str,
    frames: list[SynthFrame],
    static: list[Transform],
    dynamic: list[Timed] | None = None,
    tf_type: str = "tf2",
) -> Path:
    """A recording of ``kind``: mcap (mcap_ros2), ros1 (rosbags), ros2 (rosbags, sqlite3)."""
    store, found = items(kind, frames, static, dynamic or [], tf_type)
    if kind == "mcap":
        with path.open("wb") as handle:
            writer = McapRos2Writer(handle)
            schemas: dict[str, Any] = {}
            for topic, msgtype, log_time, message in found:
                if msgtype not in schemas:
                    text = schema_text(msgtype, Encoding.CDR)
                    schemas[msgtype] = writer.register_msgdef(msgtype, text)
                writer.write_message(topic, schemas[msgtype], plain(message), log_time, log_time)
            writer.finish()
        return path
    return write_bag(path, "ros1" if kind == "ros1" else "ros2-sqlite3", items=found, store=store)
