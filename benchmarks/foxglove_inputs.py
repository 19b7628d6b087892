"""Frame rate on a Foxglove SDK recording next to the same frames as sensor_msgs CDR.

Renders N frames of the lab preset and writes the same three streams (rgb8, 16UC1 depth and
the camera model) as sensor_msgs Image + CameraInfo in ROS 2 CDR, and with the ``foxglove-sdk``
writer as foxglove.RawImage + CameraCalibration in protobuf and in JSON. After a warm-up it
times, the files in turn in each round: reading the frames (``open_recording(...).frames()``)
and a one-worker ``run`` with one detector. Prints frames per second
per file and each one's ratio to CDR. Usage: ``python benchmarks/foxglove_inputs.py [--frames N]
[--rounds R]`` (needs the dev extra, for foxglove-sdk).
"""

from __future__ import annotations

import argparse
import base64
import json
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove.channels import CameraCalibrationChannel, RawImageChannel
from foxglove.messages import CameraCalibration, RawImage, Timestamp

from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.io.recording import open_recording
from peoplepose.jobs.runner import run
from peoplepose.pipeline.settings import RunSettings
from peoplepose.synth.render import SynthFrame, render_frames

SCENE, SEED, FPS = "lab", 0, 30.0
SETTINGS = RunSettings(detectors=("ppm",), scene=False)


def _raw(pixels: np.ndarray, encoding: str, stamp: int) -> dict[str, Any]:
    data = np.ascontiguousarray(pixels).tobytes()
    height, width = pixels.shape[:2]
    sec, nsec = divmod(stamp, 1_000_000_000)
    return {
        "timestamp": {"sec": sec, "nsec": nsec},
        "frame_id": "camera",
        "width": width,
        "height": height,
        "encoding": encoding,
        "step": len(data) // height,
        "data": data,
    }


def _calibration(frame: SynthFrame) -> dict[str, Any]:
    c = frame.camera
    sec, nsec = divmod(frame.stamp_ns, 1_000_000_000)
    return {
        "timestamp": {"sec": sec, "nsec": nsec},
        "frame_id": "camera",
        "width": c.width,
        "height": c.height,
        "distortion_model": "plumb_bob",
        "D": [0.0] * 5,
        "K": [c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0],
    }


def write_ros(path: Path, frames: list[SynthFrame]) -> Path:
    """The frames as sensor_msgs Image (rgb8, 16UC1) + CameraInfo in ROS 2 CDR."""
    with AtomicMcapWriter(path, Encoding.CDR) as writer:
        ids = {
            "/calibration": writer.typed_channel("/calibration", CAMERA_INFO),
            "/depth": writer.typed_channel("/depth", IMAGE),
            "/color": writer.typed_channel("/color", IMAGE),
        }
        for frame in frames:
            stamp = frame.stamp_ns
            info = camera_info_message(pinhole_info(frame.camera), stamp, "camera")
            writer.write(ids["/calibration"], stamp, info)
            depth = image_message(frame.depth_mm.astype("<u2"), "16UC1", stamp, "camera")
            writer.write(ids["/depth"], stamp, depth)
            writer.write(ids["/color"], stamp, image_message(frame.rgb, "rgb8", stamp, "camera"))
    return path


def write_foxglove(path: Path, frames: list[SynthFrame], encoding: str) -> Path:
    """The frames as a Foxglove SDK recording in protobuf (typed channels) or JSON."""
    context = foxglove.Context()
    log: dict[str, Callable[[dict[str, Any], int], None]] = {}
    kinds = {"/depth": "RawImage", "/color": "RawImage", "/calibration": "CameraCalibration"}
    for topic, kind in kinds.items():
        if encoding == "protobuf":
            typed = RawImageChannel if kind == "RawImage" else CameraCalibrationChannel
            cls = RawImage if kind == "RawImage" else CameraCalibration
            channel = typed(topic, context=context)

            def log_protobuf(
                fields: dict[str, Any], at: int, c: Any = channel, m: Any = cls
            ) -> None:
                c.log(m(**{**fields, "timestamp": Timestamp(**fields["timestamp"])}), log_time=at)

            log[topic] = log_protobuf
        else:
            schema = foxglove.Schema(name=f"foxglove.{kind}", encoding="jsonschema", data=b"{}")
            plain = foxglove.Channel(topic, schema=schema, message_encoding="json", context=context)

            def log_json(fields: dict[str, Any], at: int, c: foxglove.Channel = plain) -> None:
                if "data" in fields:
                    fields = {**fields, "data": base64.b64encode(fields["data"]).decode()}
                c.log(json.dumps(fields), log_time=at)

            log[topic] = log_json
    with foxglove.open_mcap(path, context=context):
        for frame in frames:
            log["/calibration"](_calibration(frame), frame.stamp_ns)
            log["/depth"](
                _raw(frame.depth_mm.astype("<u2"), "16UC1", frame.stamp_ns), frame.stamp_ns
            )
            log["/color"](_raw(frame.rgb, "rgb8", frame.stamp_ns), frame.stamp_ns)
    return path


def read_fps(path: Path) -> float:
    """Frames per second of ``open_recording(path).frames()``."""
    started = time.perf_counter()
    with open_recording(path) as recording:
        count = sum(1 for _ in recording.frames())
    return count / (time.perf_counter() - started)


def run_fps(path: Path, out: Path, frames: int) -> float:
    """Frames per second of a one-worker ``run`` with ppm (tables and MCAP; no report)."""
    started = time.perf_counter()
    result = run([path], out, SETTINGS, jobs=1, quiet=True, report=False)
    elapsed = time.perf_counter() - started
    if result.failures:
        raise SystemExit(f"run failed: {result.failures}")
    return frames / elapsed


def main() -> None:
    """Write the three files, time them round by round, print the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        frames = list(render_frames(SCENE, args.frames, SEED, FPS))
        files = {
            "sensor_msgs CDR": write_ros(folder / "ros.mcap", frames),
            "foxglove protobuf": write_foxglove(folder / "fox_pb.mcap", frames, "protobuf"),
            "foxglove JSON": write_foxglove(folder / "fox_json.mcap", frames, "json"),
        }
        reads: dict[str, list[float]] = {name: [] for name in files}
        runs: dict[str, list[float]] = {name: [] for name in files}
        for round_ in range(args.rounds + 1):  # round 0 warms up (imports, typestores)
            for index, (name, path) in enumerate(files.items()):
                read = read_fps(path)
                ran = run_fps(path, folder / f"out_{round_}_{index}", args.frames)
                if round_:
                    reads[name].append(read)
                    runs[name].append(ran)
        base_read = statistics.median(reads["sensor_msgs CDR"])
        base_run = statistics.median(runs["sensor_msgs CDR"])
        print(f"{args.frames} frames 640x480 (rgb8 + 16UC1 + calibration), {args.rounds} rounds")
        print(f"{'file':20} {'read fps':>9} {'ratio':>6} {'run ppm fps':>12} {'ratio':>6}")
        for name in files:
            read, ran = statistics.median(reads[name]), statistics.median(runs[name])
            print(
                f"{name:20} {read:9.1f} {read / base_read:6.2f} {ran:12.1f} {ran / base_run:6.2f}"
            )


if __name__ == "__main__":
    main()
