"""The UC3M frame folders: ``<name>_rgb.png``, ``<name>_depth.png`` with
``<name>_depth_params.yaml`` (8-bit depth, metres = (v - beta) / alpha, v = 0 no reading),
and ``<name>_user_mask.png``; read as Frames, or imported into an MCAP recording (rgb8,
32FC1 depth, mono8 labels, CameraInfo)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
import yaml

from peoplepose.errors import ParameterError, RecordingError
from peoplepose.frame import CameraModel, Frame
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.output import AtomicMcapWriter

DEPTH_SUFFIX = "_depth.png"


@dataclass(frozen=True)
class Uc3mFrame:
    """One UC3M frame as stored: any of rgb and labels may be missing."""

    name: str
    rgb: npt.NDArray[np.uint8] | None
    depth: npt.NDArray[np.float32]
    labels: npt.NDArray[np.uint8] | None
    alpha: float
    beta: float


def frame_names(src_dir: str | Path) -> list[str]:
    """The frame prefixes of a folder, in name order (every prefix has a depth image)."""
    src = Path(src_dir)
    if not src.is_dir():
        raise FileNotFoundError(2, "no such directory", str(src))
    names = sorted(p.name[: -len(DEPTH_SUFFIX)] for p in src.glob(f"*{DEPTH_SUFFIX}"))
    if not names:
        raise RecordingError(src, f"no <name>{DEPTH_SUFFIX} frames in this folder")
    return names


def depth_params(path: Path) -> tuple[float, float]:
    """(alpha, beta) from an OpenCV ``%YAML:1.0`` depth parameter file."""
    storage = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    try:
        alpha = storage.getNode("alpha").real()
        beta = storage.getNode("beta").real()
    finally:
        storage.release()
    if not np.isfinite(alpha) or alpha <= 0 or not np.isfinite(beta):
        raise RecordingError(path, f"alpha must be > 0 and beta finite, got {alpha}, {beta}")
    return alpha, beta


def decode_depth(raw: npt.NDArray[np.uint8], alpha: float, beta: float) -> npt.NDArray[np.float32]:
    """8-bit stored depth to float32 metres, NaN where v = 0."""
    metres = (raw.astype(np.float32) - np.float32(beta)) / np.float32(alpha)
    metres[(raw == 0) | (metres <= 0)] = np.nan
    return metres


def labels_from_mask(mask: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """A user mask as stored (grey ids, or colours on black) to a uint8 multimask."""
    if mask.ndim == 2:
        return mask.astype(np.uint8)
    colours, inverse = np.unique(mask.reshape(-1, mask.shape[2]), axis=0, return_inverse=True)
    coloured = colours.any(axis=1)
    ids = np.zeros(len(colours), dtype=np.int64)
    ids[coloured] = np.arange(1, int(coloured.sum()) + 1)
    return ids[inverse.reshape(-1)].reshape(mask.shape[:2]).astype(np.uint8)


def _read(path: Path, flags: int) -> npt.NDArray[np.uint8] | None:
    if not path.exists():
        return None
    image = cv2.imread(str(path), flags)
    if image is None:
        raise RecordingError(path, "not a readable image")
    return np.asarray(image, np.uint8)


def read_frame(src_dir: str | Path, name: str) -> Uc3mFrame:
    """One frame of a UC3M folder by its prefix."""
    src = Path(src_dir)
    depth_path = src / f"{name}{DEPTH_SUFFIX}"
    raw = _read(depth_path, cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise FileNotFoundError(2, "no such file", str(depth_path))
    if raw.ndim != 2:
        raise RecordingError(depth_path, f"depth must be one 8-bit channel, got shape {raw.shape}")
    alpha, beta = depth_params(src / f"{name}_depth_params.yaml")
    bgr = _read(src / f"{name}_rgb.png", cv2.IMREAD_COLOR)
    rgb = None if bgr is None else np.ascontiguousarray(bgr[:, :, ::-1])
    mask = _read(src / f"{name}_user_mask.png", cv2.IMREAD_UNCHANGED)
    labels = None if mask is None else labels_from_mask(mask)
    for label, image in (("rgb", rgb), ("user_mask", labels)):
        if image is not None and image.shape[:2] != raw.shape:
            raise RecordingError(
                src / f"{name}_{label}.png",
                f"size {image.shape[:2]} differs from the depth's {raw.shape}",
            )
    return Uc3mFrame(name, rgb, decode_depth(raw, alpha, beta), labels, alpha, beta)


def read_frames(src_dir: str | Path) -> Iterator[Uc3mFrame]:
    """Every frame of a UC3M folder, in name order."""
    for name in frame_names(src_dir):
        yield read_frame(src_dir, name)


def to_frame(frame: Uc3mFrame, camera: CameraModel | None = None, index: int = 0) -> Frame:
    """A UC3M frame as a pipeline Frame (Kinect intrinsics unless given)."""
    height, width = frame.depth.shape
    return Frame(
        rgb=frame.rgb,
        depth=frame.depth,
        camera=camera or CameraModel.kinect_default(width, height),
        labels=frame.labels,
        frame_id=frame.name,
        index=index,
    )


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
    """A UC3M frame folder as an MCAP recording, one frame per prefix in name order; raises
    RecordingError naming a frame or file that cannot be read, ParameterError for a bad
    ``fps`` or CameraInfo, OutputError when ``out`` cannot be written."""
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
