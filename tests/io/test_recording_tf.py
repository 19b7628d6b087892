"""The floor from a recording's tf: /tf_static and /tf in MCAP, ROS 1 and ROS 2 bags, read
end to end into Frame.tf_floor and used by the detectors as the floor ``tf``."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pytest
import tfmaker
from mcaptools import rewritten

from peoplepose.detectors import make_detector
from peoplepose.detectors.floor import CARRIED, FITTED, TF, FloorTracker
from peoplepose.errors import RecordingError
from peoplepose.frame import Frame
from peoplepose.io.messages.tf import Transform
from peoplepose.io.recording import open_recording
from peoplepose.io.transforms import quaternion
from peoplepose.synth.families import scene_source
from peoplepose.synth.recording import LINK_TO_OPTICAL, camera_transforms

KINDS = ("mcap", "ros1", "ros2")
SUFFIX = {"mcap": ".mcap", "ros1": ".bag", "ros2": ""}
HEAD_M = 1.4


def _static(stamp_ns: int) -> list[Transform]:
    return camera_transforms(scene_source(tfmaker.SCENE).layout(tfmaker.SEED).camera, stamp_ns)


def _frames(path: Path, start: int | None = None, end: int | None = None) -> list[Frame]:
    with open_recording(path) as rec:
        return list(rec.frames(start, end))


@pytest.mark.parametrize("kind", KINDS)
def test_the_floor_from_tf_static_is_the_rigs_and_the_detectors_take_it(
    kind: str, tmp_path: Path
) -> None:
    synth = tfmaker.office_frames(3)
    path = tfmaker.write(tmp_path / f"rec{SUFFIX[kind]}", kind, synth, _static(synth[0].stamp_ns))
    normal, offset = tfmaker.true_floor()
    frames = _frames(path)
    assert len(frames) == 3
    fusion = make_detector("fusion")
    table_tf = make_detector("tabletop", floor_from_tf=True)
    table = make_detector("tabletop")
    for frame in frames:
        assert frame.tf_floor is not None and frame.tf_floor.base_frame == "base_footprint"
        np.testing.assert_allclose(frame.tf_floor.normal, normal, atol=1e-12)
        assert frame.tf_floor.offset_m == pytest.approx(offset, abs=1e-12)
        floor = FloorTracker(from_tf=True).floor(frame)
        assert floor.source == TF and floor.plane is not None
        np.testing.assert_allclose(floor.plane.normal, normal, atol=1e-12)
        assert floor.plane.camera_height_m == pytest.approx(offset, abs=1e-12)
        assert floor.plane.inliers > 0  # the part of the office floor in view lies on it
        assert fusion.detect(frame).floor == TF
        assert table_tf.detect(frame).floor == TF
        assert table.detect(frame).floor == FITTED  # the paper's floor stays the default


def _tilt(angle: float) -> tuple[float, float, float, float]:
    """A camera_link pitched ``angle`` about its y axis (REP 103: positive looks down)."""
    return (0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2))


def _tilted_floor(angle: float) -> tuple[np.ndarray, float]:
    c, s = math.cos(angle), math.sin(angle)
    link = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    optical = link @ LINK_TO_OPTICAL
    return optical[2], HEAD_M


@pytest.mark.parametrize(("kind", "tf_type"), [("mcap", "tf2"), ("ros1", "tf"), ("ros2", "tf2")])
def test_a_dynamic_tf_is_interpolated_at_each_frame_stamp(
    kind: str, tf_type: str, tmp_path: Path
) -> None:
    synth = tfmaker.office_frames(4)
    first = synth[0].stamp_ns
    static = [
        Transform("base_footprint", "head", first, (0.0, 0.0, HEAD_M), (0.0, 0.0, 0.0, 1.0)),
        Transform(
            "camera_link", tfmaker.OPTICAL, first, (0.0, 0.0, 0.0), quaternion(LINK_TO_OPTICAL)
        ),
    ]

    def angle(stamp: int) -> float:  # a head tilting down at 0.5 rad/s
        return 0.2 + 0.5 * (stamp - first) / 1e9

    samples = [first - 10_000_000 + k * 25_000_000 for k in range(8)]  # 40 Hz, off the frames
    dynamic = [
        (t, [Transform("head", "camera_link", t, (0.0, 0.0, 0.0), _tilt(angle(t)))])
        for t in samples
    ]
    path = tfmaker.write(tmp_path / f"rec{SUFFIX[kind]}", kind, synth, static, dynamic, tf_type)
    frames = _frames(path)
    assert [f.stamp_ns for f in frames] == [s.stamp_ns for s in synth]
    for frame in frames:
        assert not any(frame.stamp_ns == t for t in samples)  # each one interpolated
        normal, offset = _tilted_floor(angle(frame.stamp_ns))  # slerp about one axis: linear
        assert frame.tf_floor is not None
        np.testing.assert_allclose(frame.tf_floor.normal, normal, atol=1e-9)
        assert frame.tf_floor.offset_m == pytest.approx(offset, abs=1e-12)
    assert not np.allclose(frames[0].tf_floor.normal, frames[-1].tf_floor.normal, atol=1e-3)
    later = frames[2]  # a slice's read gives its frames the floor a whole read gives them
    sliced = _frames(path, later.log_time_ns, frames[3].log_time_ns)
    assert [f.index for f in sliced] == [2] and sliced[0].tf_floor == later.tf_floor


def test_a_frame_past_the_dynamic_samples_by_more_than_the_margin_has_no_tf_floor(
    tmp_path: Path,
) -> None:
    synth = tfmaker.office_frames(2)
    first = synth[0].stamp_ns
    static = [
        Transform("base_footprint", "camera_link", first, (0.0, 0.0, HEAD_M), _tilt(0.2)),
    ]
    old = first - 400_000_000
    link = Transform(
        "camera_link", tfmaker.OPTICAL, old, (0.0, 0.0, 0.0), quaternion(LINK_TO_OPTICAL)
    )
    frames = _frames(tfmaker.write(tmp_path / "rec.mcap", "mcap", synth, static, [(old, [link])]))
    assert [f.tf_floor for f in frames] == [None, None]  # the sample is 0.4 s before


def test_a_chain_that_reaches_no_base_frame_falls_back_to_fitting(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    synth = tfmaker.office_frames(2)
    mount = Transform(
        "mount", tfmaker.OPTICAL, synth[0].stamp_ns, (0.0, 0.0, 1.0), quaternion(LINK_TO_OPTICAL)
    )
    path = tfmaker.write(tmp_path / "rec.bag", "ros1", synth, [mount])
    with caplog.at_level(logging.WARNING, logger="peoplepose.io.tf_floors"):
        frames = _frames(path)
    assert [f.tf_floor for f in frames] == [None, None]
    told = [r.getMessage() for r in caplog.records if "no chain" in r.getMessage()]
    assert len(told) == 1 and str(path) in told[0] and "base_footprint" in told[0]
    fusion = make_detector("fusion")  # holds its floor: fitted, then carried or refitted
    floors = [fusion.detect(frame).floor for frame in frames]
    assert floors[0] == FITTED and set(floors) <= {FITTED, CARRIED}
    table = make_detector("tabletop", floor_from_tf=True)
    assert [table.detect(frame).floor for frame in frames] == [FITTED, FITTED]


def test_truncated_tf_bytes_are_a_recording_error_naming_the_file(tmp_path: Path) -> None:
    synth = tfmaker.office_frames(2)
    good = tfmaker.write(tmp_path / "good.mcap", "mcap", synth, _static(synth[0].stamp_ns))
    bad = rewritten(
        good, tmp_path / "bad.mcap", payload=lambda t, d: d[:-9] if t == "/tf_static" else d
    )
    with pytest.raises(RecordingError, match=r"bad\.mcap \[/tf_static\]: malformed TFMessage"):
        _frames(bad)


@pytest.mark.parametrize(
    ("translation", "rotation", "why"),
    [
        ((0.0, float("nan"), 1.0), (0.0, 0.0, 0.0, 1.0), "not finite"),
        ((0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 0.0), "rotation of norm 0"),
    ],
)
def test_a_dynamic_transform_with_bad_numbers_is_a_recording_error(
    translation: tuple[float, float, float],
    rotation: tuple[float, float, float, float],
    why: str,
    tmp_path: Path,
) -> None:
    synth = tfmaker.office_frames(2)
    stamp = synth[0].stamp_ns
    broken = Transform("base_footprint", tfmaker.OPTICAL, stamp, translation, rotation)
    path = tfmaker.write(tmp_path / "rec", "ros2", synth, [], [(stamp, [broken])])
    with pytest.raises(RecordingError, match=rf"rec \[/tf\]: malformed TFMessage.*{why}"):
        _frames(path)
