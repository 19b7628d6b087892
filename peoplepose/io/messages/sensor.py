"""Serialised sensor_msgs Image and CameraInfo payloads (ROS 2 CDR) built from arrays."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from peoplepose.frame import CameraModel
from peoplepose.io.messages.definitions import Encoding, make_header, serialize, typestore

IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"


def image_message(array: npt.NDArray[Any], encoding: str, stamp_ns: int, frame_id: str) -> bytes:
    """A sensor_msgs/msg/Image of a little-endian array, rows unpadded."""
    store = typestore(Encoding.CDR)
    flat = np.ascontiguousarray(array)
    message = store.types[IMAGE](
        header=make_header(store, stamp_ns, frame_id),
        height=flat.shape[0],
        width=flat.shape[1],
        encoding=encoding,
        is_bigendian=0,
        step=flat.strides[0],
        data=flat.reshape(-1).view(np.uint8),
    )
    return serialize(message, IMAGE, Encoding.CDR)


def pinhole_info(camera: CameraModel) -> dict[str, Any]:
    """The CameraInfo fields (width, height, distortion_model, d, k, r, p) of a
    distortion-free pinhole camera."""
    k = [camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0]
    return {
        "width": camera.width,
        "height": camera.height,
        "distortion_model": "plumb_bob",
        "d": [0.0] * 5,
        "k": k,
        "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        "p": [*k[:3], 0.0, *k[3:6], 0.0, *k[6:], 0.0],
    }


def camera_info_message(info: dict[str, Any], stamp_ns: int, frame_id: str) -> bytes:
    """A sensor_msgs/msg/CameraInfo of the fields ``pinhole_info`` names."""
    store = typestore(Encoding.CDR)
    roi = store.types["sensor_msgs/msg/RegionOfInterest"](
        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
    )
    message = store.types[CAMERA_INFO](
        header=make_header(store, stamp_ns, frame_id),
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
