"""Foxglove SDK recordings (written with ``foxglove-sdk``): foxglove.RawImage, CompressedImage and
CameraCalibration in protobuf and JSON read as the same frames as sensor_msgs, and bad input
fails in one line naming the file and topic."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import cv2
import foxglove
import numpy as np
import pytest
from foxglove.messages import RawImage
from foxglovemaker import CALIBRATION, COLOUR, DEPTH, FRAME_ID, LABELS, Fields, write_foxglove

from peoplepose.cli import main
from peoplepose.errors import DecodeError, StreamError
from peoplepose.frame import Frame
from peoplepose.io.recording import open_recording
from peoplepose.synth import write_recording
from peoplepose.synth.render import SynthFrame, render_frames

FRAMES, WIDTH, HEIGHT = 3, 320, 240
ENCODINGS = ("protobuf", "json")


@pytest.fixture(scope="module")
def rendered() -> list[SynthFrame]:
    """Three frames of the lab preset (two people), small."""
    return list(render_frames("lab", FRAMES, 0, 30.0, WIDTH, HEIGHT))


@pytest.fixture(scope="module")
def ros_frames(tmp_path_factory: pytest.TempPathFactory) -> list[Frame]:
    """The same frames read from the sensor_msgs (CDR) recording of the same scene and seed."""
    out = tmp_path_factory.mktemp("ros") / "lab.mcap"
    write_recording(out, "lab", FRAMES, 0, 30.0, WIDTH, HEIGHT)
    with open_recording(out) as recording:
        return list(recording.frames())


def frames_of(path: Path, **topics: str) -> list[Frame]:
    with open_recording(path, **topics) as recording:
        return list(recording.frames())


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("depth", ["16UC1", "32FC1"])
def test_raw_images_read_as_the_sensor_msgs_frames(
    tmp_path: Path,
    rendered: list[SynthFrame],
    ros_frames: list[Frame],
    encoding: str,
    depth: str,
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, depth, "rgb8", labels=True)
    with open_recording(path) as recording:
        roles = {role: s.topic for role, s in recording.roles.items()}
        frames = list(recording.frames())
    assert roles == {"depth": DEPTH, "rgb": COLOUR, "labels": LABELS, "info": CALIBRATION}
    assert len(frames) == len(ros_frames) == FRAMES
    for frame, ros in zip(frames, ros_frames, strict=True):
        assert frame.depth.dtype == np.float32
        assert np.array_equal(frame.depth, ros.depth, equal_nan=True)
        assert frame.rgb is not None and np.array_equal(frame.rgb, ros.rgb)
        assert frame.labels is not None and np.array_equal(frame.labels, ros.labels)
        assert frame.camera == ros.camera
        assert (frame.stamp_ns, frame.index, frame.log_time_ns) == (
            ros.stamp_ns,
            ros.index,
            ros.log_time_ns,
        )
        assert frame.frame_id == FRAME_ID


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("colour", ["bgr8", "rgba8", "png", "jpeg"])
def test_colour_encodings_and_compressed_formats_give_rgb(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str, colour: str
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, colour=colour)
    frames = frames_of(path)
    for frame, source in zip(frames, rendered, strict=True):
        assert frame.rgb is not None and frame.rgb.shape == (HEIGHT, WIDTH, 3)
        if colour == "jpeg":  # lossy: near the source, and in RGB order (not BGR)
            error = np.abs(frame.rgb.astype(int) - source.rgb).mean()
            swapped = np.abs(frame.rgb[:, :, ::-1].astype(int) - source.rgb).mean()
            assert error < 4 < swapped
        else:
            assert np.array_equal(frame.rgb, source.rgb)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_the_calibrations_intrinsics_are_the_camera_model(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    def calibrate(topic: str, fields: Fields) -> Fields:
        if topic == CALIBRATION:
            fields["K"] = [301.25, 0.0, 158.75, 0.0, 299.5, 121.0, 0.0, 0.0, 1.0]
        return fields

    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, edit=calibrate)
    camera = frames_of(path)[0].camera
    assert (camera.fx, camera.fy, camera.cx, camera.cy) == (301.25, 299.5, 158.75, 121.0)
    assert (camera.width, camera.height) == (WIDTH, HEIGHT)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_frames_are_stamped_with_the_image_timestamps_not_the_log_times(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, log_delay_ns=7_000_000)
    frames = frames_of(path)
    assert [f.stamp_ns for f in frames] == [f.stamp_ns for f in rendered]
    assert [f.log_time_ns for f in frames] == [f.stamp_ns + 7_000_000 for f in rendered]


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_messages_without_a_timestamp_are_stamped_with_their_log_time(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, stamped=False)
    frames = frames_of(path)
    assert [f.stamp_ns for f in frames] == [f.stamp_ns for f in rendered]
    assert all(f.rgb is not None for f in frames)


def test_info_lists_the_foxglove_streams_and_roles(
    tmp_path: Path, rendered: list[SynthFrame], capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, "protobuf", colour="jpeg")
    assert main(["info", str(path)]) == 0
    lines = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines() if line}
    assert lines[DEPTH][1:4] == ["foxglove.RawImage", "protobuf", "16UC1"]
    assert lines[DEPTH][-1] == "depth"
    assert lines[COLOUR][1:4] == ["foxglove.CompressedImage", "protobuf", "jpeg"]
    assert lines[COLOUR][-1] == "rgb"
    assert lines[CALIBRATION][1] == "foxglove.CameraCalibration"
    assert lines[CALIBRATION][-1] == "info"


def _set(topic: str, **changes: Any) -> Any:
    """An edit that changes fields of one topic's messages."""

    def edit(at: str, fields: Fields) -> Fields:
        return {**fields, **changes} if at == topic else fields

    return edit


def _one_line_error(err: pytest.ExceptionInfo[Exception], path: Path, topic: str) -> str:
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"{path} [{topic}]: ")
    return text


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_depth_image_shorter_than_it_claims_fails_naming_file_and_topic(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    edit = _set(DEPTH, data=b"\0" * (WIDTH * 2 * 10))
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, edit=edit)
    with pytest.raises(DecodeError) as err:
        frames_of(path)
    assert "image data has 6400 bytes" in _one_line_error(err, path, DEPTH)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_colour_image_of_another_size_than_the_depth_fails(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    small = cv2.imencode(".png", np.zeros((HEIGHT // 2, WIDTH // 2, 3), np.uint8))[1].tobytes()
    edit = _set(COLOUR, data=small)
    path = write_foxglove(tmp_path / "fox.mcap", rendered, encoding, colour="png", edit=edit)
    with pytest.raises(DecodeError) as err:
        frames_of(path)
    assert "rgb image is (120, 160), depth (240, 320)" in _one_line_error(err, path, COLOUR)


def test_a_calibration_of_another_size_than_the_depth_fails(
    tmp_path: Path, rendered: list[SynthFrame]
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, edit=_set(CALIBRATION, width=640))
    with pytest.raises(DecodeError) as err:
        frames_of(path)
    assert "is 640x240 but depth is 320x240" in _one_line_error(err, path, CALIBRATION)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_depth_stream_in_a_colour_encoding_is_refused(
    tmp_path: Path, rendered: list[SynthFrame], encoding: str
) -> None:
    path = write_foxglove(
        tmp_path / "yuv.mcap", rendered, encoding, colour=None, edit=_set(DEPTH, encoding="yuyv")
    )
    with open_recording(path) as recording:
        assert "depth" not in recording.roles
    with pytest.raises(StreamError) as err:
        open_recording(path, depth_topic=DEPTH)
    text = _one_line_error(err, path, DEPTH)
    assert "cannot use foxglove.RawImage (yuyv) as the depth stream" in text


def test_a_json_image_whose_data_is_not_base64_fails(
    tmp_path: Path, rendered: list[SynthFrame]
) -> None:
    path = write_foxglove(tmp_path / "fox.mcap", rendered, "json", edit=_set(DEPTH, data="*AA="))
    with pytest.raises(DecodeError) as err:
        frames_of(path)
    text = _one_line_error(err, path, DEPTH)
    assert "not a valid json foxglove.RawImage (ValueError: 'data' is not base64 text" in text


def _write_raw_protobuf(path: Path, schema: bytes, payload: bytes, times: list[int]) -> Path:
    """One foxglove.RawImage protobuf channel of ``payload`` messages, written by foxglove-sdk."""
    context = foxglove.Context()
    channel = foxglove.Channel(
        DEPTH,
        schema=foxglove.Schema(name="foxglove.RawImage", encoding="protobuf", data=schema),
        message_encoding="protobuf",
        context=context,
    )
    with foxglove.open_mcap(path, context=context):
        for time in times:
            channel.log(payload, log_time=time)
    return path


@pytest.mark.parametrize(
    ("schema", "payload", "expected"),
    [
        (RawImage.get_schema().data, b"\x0a\xff\xff", "message is not a valid protobuf"),
        (b"not a descriptor set", b"", "protobuf schema 'foxglove.RawImage' cannot be read"),
    ],
)
def test_protobuf_bytes_or_schema_that_do_not_parse_fail(
    tmp_path: Path, schema: bytes, payload: bytes, expected: str
) -> None:
    path = _write_raw_protobuf(tmp_path / "fox.mcap", schema, payload, [10**9, 2 * 10**9])
    with pytest.raises(DecodeError) as err:
        frames_of(path, depth_topic=DEPTH)
    assert expected in _one_line_error(err, path, DEPTH)


def test_cli_run_on_a_broken_foxglove_recording_prints_one_line(
    tmp_path: Path, rendered: list[SynthFrame], capsys: pytest.CaptureFixture[str]
) -> None:
    edit = _set(DEPTH, step=WIDTH)  # shorter than a 16-bit row
    path = write_foxglove(tmp_path / "fox.mcap", rendered, edit=edit)
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--jobs", "1", "--quiet"])
    assert code == 1
    errors = [line for line in capsys.readouterr().err.splitlines() if str(path) in line]
    assert errors and all(f"[{DEPTH}]" in line for line in errors)
    assert any("step 320 is shorter than a 320-pixel 16uc1 row" in line for line in errors)


def test_json_schema_of_the_test_files_is_foxgloves(tmp_path: Path, rendered: list[Any]) -> None:
    """The JSON recordings really are JSON channels with jsonschema schemas, as Foxglove's."""
    from mcap.reader import make_reader

    path = write_foxglove(tmp_path / "fox.mcap", rendered, "json", colour="jpeg")
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    kinds = {
        c.topic: (c.message_encoding, summary.schemas[c.schema_id].encoding)
        for c in summary.channels.values()
    }
    assert set(kinds.values()) == {("json", "jsonschema")}
    schema = json.loads(summary.schemas[1].data)
    assert schema["title"].startswith("foxglove.")
