"""Turn folders of frames into MCAP recordings (rgb8, 32FC1 depth, mono8 labels, CameraInfo)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from peoplepose.errors import ParameterError, RecordingError
from peoplepose.frame import CameraModel
from peoplepose.io.mcapout import AtomicMcapWriter
from peoplepose.io.msgs import Encoding
from peoplepose.io.sensormsgs import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.uc3m import frame_names, read_frame

RGB_TOPIC = "/camera/rgb/image_raw"
DEPTH_TOPIC = "/camera/depth/image"
LABELS_TOPIC = "/camera/user_mask"
INFO_TOPIC = "/camera/depth/camera_info"
FRAME_ID = "camera_depth_optical_frame"
START_NS = 1_000_000_000


def _matrix(doc: dict[str, Any], *names: str) -> list[float] | None:
    for name in names:
        value = doc.get(name)
        if isinstance(value, dict):
            value = value.get("data")
        if value is not None:
            return [float(v) for v in value]
    return None


def read_camera_info(path: Path) -> dict[str, Any]:
    """A ROS CameraInfo YAML (``rostopic echo`` or camera_calibration_parsers layout)."""
    try:
        with path.open() as handle:
            doc = next(yaml.safe_load_all(handle), None)
    except (OSError, yaml.YAMLError) as err:
        raise RecordingError(path, f"not a readable CameraInfo YAML: {err}") from err
    if not isinstance(doc, dict):
        raise RecordingError(path, "not a CameraInfo YAML (no mapping)")
    k = _matrix(doc, "K", "k", "camera_matrix")
    width = doc.get("width", doc.get("image_width"))
    height = doc.get("height", doc.get("image_height"))
    if k is None or len(k) != 9 or width is None or height is None:
        raise RecordingError(path, "CameraInfo YAML needs K (camera_matrix), width and height")
    identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    p = _matrix(doc, "P", "p", "projection_matrix") or [*k[:3], 0.0, *k[3:6], 0.0, *k[6:], 0.0]
    return {
        "width": int(width),
        "height": int(height),
        "distortion_model": str(doc.get("distortion_model", "plumb_bob")),
        "d": _matrix(doc, "D", "d", "distortion_coefficients") or [0.0] * 5,
        "k": k,
        "r": _matrix(doc, "R", "r", "rectification_matrix") or identity,
        "p": p,
    }


def import_uc3m(
    src_dir: Path, out: Path, fps: float = 5.0, camera_info: Path | None = None
) -> Path:
    """A UC3M frame folder as an MCAP recording, one frame per prefix in name order."""
    if not fps > 0:
        raise ParameterError(f"fps must be > 0, got {fps}")
    src_dir, out = Path(src_dir), Path(out)
    names = frame_names(src_dir)
    info = read_camera_info(camera_info) if camera_info is not None else None
    period_ns = round(1e9 / fps)
    with AtomicMcapWriter(out, Encoding.CDR) as writer:
        channels = {
            topic: writer.typed_channel(topic, typename)
            for topic, typename in (
                (INFO_TOPIC, CAMERA_INFO),
                (DEPTH_TOPIC, IMAGE),
                (RGB_TOPIC, IMAGE),
                (LABELS_TOPIC, IMAGE),
            )
        }
        for i, name in enumerate(names):
            frame = read_frame(src_dir, name)
            height, width = frame.depth.shape
            frame_info = info or pinhole_info(CameraModel.kinect_default(width, height))
            if (frame_info["height"], frame_info["width"]) != (height, width):
                raise RecordingError(
                    camera_info or src_dir,
                    f"CameraInfo is {frame_info['width']}x{frame_info['height']} but frame "
                    f"{name!r} is {width}x{height}",
                )
            stamp = START_NS + i * period_ns
            payloads = [
                (INFO_TOPIC, camera_info_message(frame_info, stamp, FRAME_ID)),
                (DEPTH_TOPIC, image_message(frame.depth, "32FC1", stamp, FRAME_ID)),
            ]
            if frame.rgb is not None:
                payloads.append((RGB_TOPIC, image_message(frame.rgb, "rgb8", stamp, FRAME_ID)))
            if frame.labels is not None:
                payloads.append(
                    (LABELS_TOPIC, image_message(frame.labels, "mono8", stamp, FRAME_ID))
                )
            for topic, data in payloads:
                writer.write(channels[topic], stamp, data)
    return out
