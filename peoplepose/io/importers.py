"""Turn folders of frames into MCAP recordings (rgb8, 32FC1 depth, mono8 labels, CameraInfo)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from peoplepose.errors import ParameterError, RecordingError
from peoplepose.frame import CameraModel
from peoplepose.io.mcapout import AtomicMcapWriter
from peoplepose.io.msgs import Encoding, serialize, typestore
from peoplepose.io.uc3m import frame_names, read_frame

RGB_TOPIC = "/camera/rgb/image_raw"
DEPTH_TOPIC = "/camera/depth/image"
LABELS_TOPIC = "/camera/user_mask"
INFO_TOPIC = "/camera/depth/camera_info"
FRAME_ID = "camera_depth_optical_frame"
START_NS = 1_000_000_000
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"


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


def _kinect_info(width: int, height: int) -> dict[str, Any]:
    cam = CameraModel.kinect_default(width, height)
    k = [cam.fx, 0.0, cam.cx, 0.0, cam.fy, cam.cy, 0.0, 0.0, 1.0]
    return {
        "width": width,
        "height": height,
        "distortion_model": "plumb_bob",
        "d": [0.0] * 5,
        "k": k,
        "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        "p": [*k[:3], 0.0, *k[3:6], 0.0, *k[6:], 0.0],
    }


class _Messages:
    """Builds ROS 2 sensor_msgs messages from arrays."""

    def __init__(self) -> None:
        self.store = typestore(Encoding.CDR)
        self.types = self.store.types

    def header(self, stamp_ns: int) -> Any:
        stamp = self.types["builtin_interfaces/msg/Time"](
            sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000
        )
        return self.types["std_msgs/msg/Header"](stamp=stamp, frame_id=FRAME_ID)

    def image(self, array: npt.NDArray[Any], encoding: str, stamp_ns: int) -> bytes:
        flat = np.ascontiguousarray(array)
        message = self.types[IMAGE](
            header=self.header(stamp_ns),
            height=flat.shape[0],
            width=flat.shape[1],
            encoding=encoding,
            is_bigendian=0,
            step=flat.strides[0],
            data=flat.reshape(-1).view(np.uint8),
        )
        return serialize(message, IMAGE, Encoding.CDR)

    def camera_info(self, info: dict[str, Any], stamp_ns: int) -> bytes:
        roi = self.types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        message = self.types[CAMERA_INFO](
            header=self.header(stamp_ns),
            height=info["height"],
            width=info["width"],
            distortion_model=info["distortion_model"],
            d=np.asarray(info["d"], np.float64),
            k=np.asarray(info["k"], np.float64),
            r=np.asarray(info["r"], np.float64),
            p=np.asarray(info["p"], np.float64),
            binning_x=0,
            binning_y=0,
            roi=roi,
        )
        return serialize(message, CAMERA_INFO, Encoding.CDR)


def import_uc3m(
    src_dir: Path, out: Path, fps: float = 5.0, camera_info: Path | None = None
) -> Path:
    """A UC3M frame folder as an MCAP recording, one frame per prefix in name order."""
    if not fps > 0:
        raise ParameterError(f"fps must be > 0, got {fps}")
    src_dir, out = Path(src_dir), Path(out)
    names = frame_names(src_dir)
    info = read_camera_info(camera_info) if camera_info is not None else None
    build = _Messages()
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
            frame_info = info or _kinect_info(width, height)
            if (frame_info["height"], frame_info["width"]) != (height, width):
                raise RecordingError(
                    camera_info or src_dir,
                    f"CameraInfo is {frame_info['width']}x{frame_info['height']} but frame "
                    f"{name!r} is {width}x{height}",
                )
            stamp = START_NS + i * period_ns
            payloads = [
                (INFO_TOPIC, build.camera_info(frame_info, stamp)),
                (DEPTH_TOPIC, build.image(frame.depth, "32FC1", stamp)),
            ]
            if frame.rgb is not None:
                payloads.append((RGB_TOPIC, build.image(frame.rgb, "rgb8", stamp)))
            if frame.labels is not None:
                payloads.append((LABELS_TOPIC, build.image(frame.labels, "mono8", stamp)))
            for topic, data in payloads:
                writer.write(channels[topic], stamp, data)
    return out
