"""Foxglove SDK recordings for tests, written with the ``foxglove-sdk`` package's own MCAP writer:
synthetic RGB-D frames as foxglove.RawImage / CompressedImage / CameraCalibration, in protobuf
(the SDK's typed channels) or JSON (its generic channels, with Foxglove's JSON schemas)."""

from __future__ import annotations

import base64
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import cv2
import foxglove
import numpy as np
from foxglove.channels import CameraCalibrationChannel, CompressedImageChannel, RawImageChannel
from foxglove.messages import CameraCalibration, CompressedImage, RawImage, Timestamp

from peoplepose.frame import Frame
from peoplepose.synth.render import SynthFrame

FRAME_ID = "camera_depth_optical_frame"
DEPTH, COLOUR, LABELS, CALIBRATION = "/depth/image", "/color/image", "/user_mask", "/calibration"

_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
_BYTES = {"type": "string", "contentEncoding": "base64"}
_NUMBERS = {"type": "array", "items": {"type": "number"}}
_INTEGER, _STRING = {"type": "integer"}, {"type": "string"}
JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "foxglove.RawImage": {
        "timestamp": _TIME,
        "frame_id": _STRING,
        "width": _INTEGER,
        "height": _INTEGER,
        "encoding": _STRING,
        "step": _INTEGER,
        "data": _BYTES,
    },
    "foxglove.CompressedImage": {
        "timestamp": _TIME,
        "frame_id": _STRING,
        "data": _BYTES,
        "format": _STRING,
    },
    "foxglove.CameraCalibration": {
        "timestamp": _TIME,
        "frame_id": _STRING,
        "width": _INTEGER,
        "height": _INTEGER,
        "distortion_model": _STRING,
        **dict.fromkeys(("D", "K", "R", "P"), _NUMBERS),
    },
}
"""Foxglove's JSON schemas of the three types (the fields; ``@foxglove/schemas`` jsonschema)."""

Fields = dict[str, Any]


def raw_fields(pixels: np.ndarray, encoding: str, stamp_ns: int | None) -> Fields:
    """The fields of a foxglove.RawImage of ``pixels`` (little-endian, unpadded rows)."""
    height, width = pixels.shape[:2]
    data = np.ascontiguousarray(pixels).tobytes()
    return _stamped(
        {
            "frame_id": FRAME_ID,
            "width": width,
            "height": height,
            "encoding": encoding,
            "step": len(data) // height,
            "data": data,
        },
        stamp_ns,
    )


def _stamped(fields: Fields, stamp_ns: int | None) -> Fields:
    if stamp_ns is not None:
        fields["timestamp"] = divmod(stamp_ns, 1_000_000_000)
    return fields


def colour_fields(frame: SynthFrame, colour: str, stamp_ns: int | None) -> tuple[str, Fields]:
    """('raw' or 'compressed', fields) of a frame's colour image in ``colour``: a raw encoding
    (rgb8, bgr8, rgba8, mono8) or a compressed format (jpeg, png)."""
    if colour in ("jpeg", "png"):
        data = cv2.imencode(f".{colour}", frame.rgb[:, :, ::-1])[1].tobytes()
        return "compressed", _stamped(
            {"frame_id": FRAME_ID, "format": colour, "data": data}, stamp_ns
        )
    pixels = {
        "rgb8": frame.rgb,
        "bgr8": frame.rgb[:, :, ::-1],
        "rgba8": np.dstack([frame.rgb, np.full(frame.rgb.shape[:2], 255, np.uint8)]),
        "mono8": frame.rgb[:, :, 1],
    }[colour]
    return "raw", raw_fields(pixels, colour, stamp_ns)


def calibration_fields(frame: SynthFrame, stamp_ns: int | None) -> Fields:
    """A foxglove.CameraCalibration of the frame's camera (plumb_bob, no distortion)."""
    c = frame.camera
    return _stamped(
        {
            "frame_id": FRAME_ID,
            "width": c.width,
            "height": c.height,
            "distortion_model": "plumb_bob",
            "D": [0.0] * 5,
            "K": [c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0],
            "R": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "P": [c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        },
        stamp_ns,
    )


def depth_fields(frame: SynthFrame, encoding: str, stamp_ns: int | None) -> Fields:
    """A frame's depth as a foxglove.RawImage: 16UC1 millimetres or 32FC1 metres (NaN: none)."""
    mm = frame.depth_mm
    if encoding == "32FC1":
        metres = np.where(mm > 0, mm.astype(np.float32) * np.float32(0.001), np.nan)
        return raw_fields(metres.astype("<f4"), encoding, stamp_ns)
    return raw_fields(mm.astype("<u2"), encoding, stamp_ns)


class _Writer:
    """Typed channels (protobuf) or JSON channels of one foxglove Context, by topic."""

    def __init__(self, context: foxglove.Context, encoding: str) -> None:
        self.context = context
        self.encoding = encoding
        self.channels: dict[str, Any] = {}

    def log(self, topic: str, kind: str, fields: Fields, log_time: int) -> None:
        name = f"foxglove.{kind}"
        if topic not in self.channels:
            if self.encoding == "protobuf":
                typed = {
                    "RawImage": RawImageChannel,
                    "CompressedImage": CompressedImageChannel,
                    "CameraCalibration": CameraCalibrationChannel,
                }[kind]
                self.channels[topic] = typed(topic, context=self.context)
            else:
                schema = {"title": name, "type": "object", "properties": JSON_SCHEMAS[name]}
                self.channels[topic] = foxglove.Channel(
                    topic,
                    schema=foxglove.Schema(
                        name=name, encoding="jsonschema", data=json.dumps(schema).encode()
                    ),
                    message_encoding="json",
                    context=self.context,
                )
        channel = self.channels[topic]
        if self.encoding == "protobuf":
            message = dict(fields)
            if "timestamp" in message:
                sec, nsec = message["timestamp"]
                message["timestamp"] = Timestamp(sec=sec, nsec=nsec)
            cls = {
                "RawImage": RawImage,
                "CompressedImage": CompressedImage,
                "CameraCalibration": CameraCalibration,
            }[kind]
            channel.log(cls(**message), log_time=log_time)
            return
        message = dict(fields)
        if "timestamp" in message:
            sec, nsec = message["timestamp"]
            message["timestamp"] = {"sec": sec, "nsec": nsec}
        if isinstance(message.get("data"), bytes):  # an edit may put text there
            message["data"] = base64.b64encode(message["data"]).decode()
        channel.log(message, log_time=log_time)


Edit = Callable[[str, Fields], Fields]
"""``edit(topic, fields) -> fields``: changes a message before it is written (bad input)."""


def write_foxglove(
    path: Path,
    frames: Sequence[SynthFrame],
    encoding: str = "protobuf",
    depth: str = "16UC1",
    colour: str | None = "rgb8",
    labels: bool = False,
    calibration: bool = True,
    stamped: bool = True,
    edit: Edit | None = None,
    log_delay_ns: int = 0,
) -> Path:
    """A Foxglove SDK recording of ``frames``: messages stamped with the frame stamps (none
    without ``stamped``) and logged ``log_delay_ns`` after them."""
    context = foxglove.Context()
    writer = _Writer(context, encoding)
    with foxglove.open_mcap(path, context=context):
        for frame in frames:
            stamp = frame.stamp_ns if stamped else None
            messages = [(DEPTH, "RawImage", depth_fields(frame, depth, stamp))]
            if calibration:
                messages.append(
                    (CALIBRATION, "CameraCalibration", calibration_fields(frame, stamp))
                )
            if colour is not None:
                kind, fields = colour_fields(frame, colour, stamp)
                messages.append(
                    (COLOUR, "RawImage" if kind == "raw" else "CompressedImage", fields)
                )
            if labels:
                messages.append((LABELS, "RawImage", raw_fields(frame.labels, "mono8", stamp)))
            for topic, kind, fields in messages:
                changed = fields if edit is None else edit(topic, fields)
                writer.log(topic, kind, changed, frame.stamp_ns + log_delay_ns)
    return path


def write_foxglove_frames(path: Path, frames: Sequence[Frame], encoding: str = "protobuf") -> Path:
    """Frames read from another recording (real ones) as a Foxglove SDK recording: 32FC1 depth
    (NaN kept), rgb8 and mono8 labels where the frame has them, its camera as calibration."""
    context = foxglove.Context()
    writer = _Writer(context, encoding)
    with foxglove.open_mcap(path, context=context):
        for frame in frames:
            stamp, c = frame.stamp_ns, frame.camera
            k = [c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0]
            calibration = {"frame_id": FRAME_ID, "width": c.width, "height": c.height, "K": k}
            writer.log(CALIBRATION, "CameraCalibration", _stamped(calibration, stamp), stamp)
            writer.log(
                DEPTH, "RawImage", raw_fields(frame.depth.astype("<f4"), "32FC1", stamp), stamp
            )
            if frame.rgb is not None:
                writer.log(COLOUR, "RawImage", raw_fields(frame.rgb, "rgb8", stamp), stamp)
            if frame.labels is not None:
                labels = frame.labels.astype(np.uint8)
                writer.log(LABELS, "RawImage", raw_fields(labels, "mono8", stamp), stamp)
    return path
