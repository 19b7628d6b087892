"""Decode sensor_msgs Image / CompressedImage messages into the arrays a Frame holds.

Depth comes out as HxW float32 metres with NaN where there is no reading, colour as HxWx3
uint8 in RGB order, labels as an HxW integer multimask. Every size a message claims is
checked against its payload before any array is made.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from peoplepose.errors import DecodeError

MAX_IMAGE_BYTES = 256 * 2**20
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
JPEG_MAGIC = b"\xff\xd8"

COLOUR_ENCODINGS = frozenset({"rgb8", "bgr8", "rgba8", "bgra8", "mono8", "8uc3", "8uc1"})
DEPTH_ENCODINGS = frozenset({"16uc1", "32fc1", "mono16"})
LABEL_ENCODINGS = frozenset({"mono8", "mono16", "8uc1", "16uc1"})

# encoding -> (numpy dtype char, channels)
_LAYOUT: dict[str, tuple[str, int]] = {
    "rgb8": ("u1", 3),
    "bgr8": ("u1", 3),
    "8uc3": ("u1", 3),
    "rgba8": ("u1", 4),
    "bgra8": ("u1", 4),
    "8uc4": ("u1", 4),
    "mono8": ("u1", 1),
    "8uc1": ("u1", 1),
    "mono16": ("u2", 1),
    "16uc1": ("u2", 1),
    "32fc1": ("f4", 1),
}


def default_role(encoding: str) -> str:
    """The role an image of this encoding plays when nothing else says: 'depth' or 'rgb'."""
    enc = encoding.lower()
    return "depth" if enc in DEPTH_ENCODINGS or "compresseddepth" in enc else "rgb"


def _fail(path: str | Path, topic: str, what: str) -> DecodeError:
    return DecodeError(path, what, topic)


def raw_pixels(msg: Any, topic: str, path: str | Path) -> npt.NDArray[Any]:
    """The pixels of a sensor_msgs/Image as an HxW(xC) view, native byte order, no padding."""
    encoding = str(msg.encoding).lower()
    if encoding not in _LAYOUT:
        raise _fail(path, topic, f"unknown image encoding {msg.encoding!r}")
    kind, channels = _LAYOUT[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    itemsize = int(kind[1])
    row_bytes = width * channels * itemsize
    data = msg.data
    if height * step > MAX_IMAGE_BYTES:
        raise _fail(path, topic, f"image claims {height}x{step} bytes, over the 256 MiB limit")
    if height <= 0 or width <= 0:
        raise _fail(path, topic, f"empty image ({width}x{height})")
    if step < row_bytes:
        raise _fail(path, topic, f"step {step} is shorter than a {width}-pixel {encoding} row")
    if len(data) < height * step:
        raise _fail(
            path,
            topic,
            f"image data has {len(data)} bytes, {height}x{step} = {height * step} claimed",
        )
    buf = np.frombuffer(data, np.uint8, count=height * step)
    rows = buf.reshape(height, step)[:, :row_bytes]
    order = ">" if msg.is_bigendian and itemsize > 1 else "<"
    pixels = rows.view(f"{order}{kind}") if itemsize > 1 else rows
    shape = (height, width, channels) if channels > 1 else (height, width)
    return pixels.reshape(shape)


MILLIMETRE = np.float32(0.001)


def depth_metres(pixels: npt.NDArray[Any], *, millimetres: bool) -> npt.NDArray[np.float32]:
    """Integer millimetres or float metres to float32 metres with NaN for 0 / invalid."""
    if millimetres:
        out: npt.NDArray[np.float32] = np.multiply(pixels, MILLIMETRE, dtype=np.float32)
        with np.errstate(invalid="ignore"):  # 0 / False is the NaN wanted
            np.divide(out, pixels != 0, out=out)
        return out
    out = pixels.astype(np.float32, copy=True)
    out[~np.isfinite(out) | (out <= 0)] = np.nan
    return out


def _colour(pixels: npt.NDArray[Any], encoding: str) -> npt.NDArray[np.uint8]:
    """HxWx3 RGB; unpadded rgb8 / 8UC3 pixels are returned as they are (no copy)."""
    if pixels.ndim == 2:
        return np.repeat(pixels[:, :, None], 3, axis=2)
    if encoding in ("bgr8", "bgra8"):
        return np.ascontiguousarray(pixels[:, :, 2::-1])
    return np.ascontiguousarray(pixels[:, :, :3])


def _png_size(data: bytes, topic: str, path: str | Path) -> None:
    if len(data) >= 24 and data[12:16] == b"IHDR":
        width, height = struct.unpack(">II", data[16:24])
        if width * height * 8 > MAX_IMAGE_BYTES:
            raise _fail(path, topic, f"PNG claims {width}x{height} pixels, over the 256 MiB limit")


def _imdecode(data: bytes, flags: int, topic: str, path: str | Path) -> npt.NDArray[Any]:
    if data.startswith(PNG_MAGIC):
        _png_size(data, topic, path)
    elif not data.startswith(JPEG_MAGIC):
        raise _fail(path, topic, "compressed image is neither PNG nor JPEG")
    image = cv2.imdecode(np.frombuffer(data, np.uint8), flags)
    if image is None:
        raise _fail(path, topic, "compressed image data cannot be decoded")
    return np.asarray(image)


def _compressed_depth(data: bytes, fmt: str, topic: str, path: str | Path) -> npt.NDArray[Any]:
    start = data.find(PNG_MAGIC, 0, 64)
    if start < 0:
        raise _fail(path, topic, f"compressedDepth ({fmt!r}) payload holds no PNG")
    image = _imdecode(data[start:], cv2.IMREAD_UNCHANGED, topic, path)
    if "32fc1" in fmt:
        if start < 12:
            raise _fail(path, topic, "compressedDepth 32FC1 lacks its 12-byte header")
        quant_a, quant_b = struct.unpack("<ff", data[start - 8 : start])
        inverse = image.astype(np.float32)
        with np.errstate(divide="ignore", invalid="ignore"):
            metres = np.float32(quant_a) / (inverse - np.float32(quant_b))
        metres[image == 0] = np.nan
        return depth_metres(metres, millimetres=False)
    if image.dtype != np.uint16 or image.ndim != 2:
        raise _fail(path, topic, f"compressedDepth PNG must be 16-bit grey, got {image.dtype}")
    return depth_metres(image, millimetres=True)


def decode_compressed(
    msg: Any, topic: str, path: str | Path, role: str | None = None
) -> npt.NDArray[Any]:
    """A sensor_msgs/CompressedImage (jpeg, png, compressedDepth) as a Frame array."""
    fmt = str(msg.format).lower()
    data = bytes(msg.data) if not isinstance(msg.data, bytes) else msg.data
    role = role or default_role(fmt)
    if "compresseddepth" in fmt:
        return _compressed_depth(data, fmt, topic, path)
    if role == "labels":
        return _imdecode(data, cv2.IMREAD_UNCHANGED, topic, path)
    if role == "depth":
        image = _imdecode(data, cv2.IMREAD_UNCHANGED, topic, path)
        if image.dtype != np.uint16 or image.ndim != 2:
            raise _fail(path, topic, f"depth PNG must be 16-bit grey, got {image.dtype}")
        return depth_metres(image, millimetres=True)
    bgr = _imdecode(data, cv2.IMREAD_COLOR, topic, path)
    return np.ascontiguousarray(bgr[:, :, ::-1])


def decode_image(
    msg: Any, topic: str, path: str | Path, role: str | None = None
) -> npt.NDArray[Any]:
    """An Image or CompressedImage message as depth (float32 m), colour (RGB) or labels.

    ``role`` ('rgb', 'depth', 'labels') picks the output; without it the encoding decides.
    Colour and labels already in the output layout (unpadded rgb8, native-order labels) are
    views of ``msg.data``, so they are read-only when the message data is.
    """
    if hasattr(msg, "format"):
        return decode_compressed(msg, topic, path, role)
    encoding = str(msg.encoding).lower()
    pixels = raw_pixels(msg, topic, path)
    role = role or default_role(encoding)
    if role == "labels":
        if pixels.ndim != 2:
            raise _fail(path, topic, f"labels must be one channel, got {msg.encoding!r}")
        return np.ascontiguousarray(pixels, pixels.dtype.newbyteorder("="))
    if role == "depth":
        if encoding == "32fc1":
            return depth_metres(pixels, millimetres=False)
        if encoding in ("16uc1", "mono16"):
            return depth_metres(pixels, millimetres=True)
        raise _fail(path, topic, f"encoding {msg.encoding!r} is not a depth encoding")
    if encoding not in COLOUR_ENCODINGS | {"8uc4"} or pixels.dtype.itemsize != 1:
        raise _fail(path, topic, f"encoding {msg.encoding!r} is not a colour encoding")
    return _colour(pixels, encoding)
