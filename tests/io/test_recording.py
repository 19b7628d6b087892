"""open_recording on the real files, the imported UC3M recordings, slices and bad input."""

from __future__ import annotations

import itertools
import logging
import shutil
from pathlib import Path

import numpy as np
import pytest

from peoplepose.errors import RecordingError, StreamError
from peoplepose.io.images import decode_image
from peoplepose.io.importers.uc3m import read_frames
from peoplepose.io.recording import open_recording


def test_uc3m_import_reads_back_to_the_same_pixels(
    shared_data: Path, uc3m_depth_mcap: Path
) -> None:
    source = list(read_frames(shared_data / "uc3m" / "depth"))
    with open_recording(uc3m_depth_mcap) as rec:
        frames = list(rec.frames())
    assert [f.index for f in frames] == list(range(len(source)))
    for frame, src in zip(frames, source, strict=True):
        assert frame.depth is not None
        assert np.array_equal(frame.depth, src.depth, equal_nan=True)
        assert (frame.rgb is None) == (src.rgb is None)
        if src.rgb is not None:
            assert np.array_equal(frame.rgb, src.rgb)
        if src.labels is not None:
            assert frame.labels is not None and np.array_equal(frame.labels, src.labels)
        else:
            assert frame.labels is None
    assert frames[0].camera.fx == 525.0 and frames[0].camera.cx == 319.5


def test_depth_within_the_8bit_step_of_the_stored_png(
    shared_data: Path, uc3m_height_mcap: Path
) -> None:
    import cv2

    from peoplepose.io.importers.uc3m import depth_params

    folder = shared_data / "uc3m" / "height"
    with open_recording(uc3m_height_mcap) as rec:
        frame = next(rec.frames())
    name = sorted(p.name[: -len("_depth.png")] for p in folder.glob("*_depth.png"))[0]
    raw = cv2.imread(str(folder / f"{name}_depth.png"), cv2.IMREAD_UNCHANGED)
    alpha, beta = depth_params(folder / f"{name}_depth_params.yaml")
    valid = raw > 0
    assert frame.depth is not None
    assert np.isnan(frame.depth[~valid]).all()
    err = np.abs(frame.depth[valid] - (raw[valid] - beta) / alpha)
    assert err.max() <= 1.0 / alpha


def test_roles_and_streams_of_an_import(uc3m_depth_mcap: Path) -> None:
    with open_recording(uc3m_depth_mcap) as rec:
        roles = {role: s.topic for role, s in rec.roles.items()}
        depth = rec.roles["depth"]
        assert rec.time_range() == (depth.first_ns, depth.last_ns)
    assert roles == {
        "depth": "/camera/depth/image",
        "rgb": "/camera/rgb/image_raw",
        "labels": "/camera/user_mask",
        "info": "/camera/depth/camera_info",
    }
    assert depth.encoding == "32FC1" and depth.count == 14


def test_slices_equal_a_full_read(uc3m_depth_mcap: Path) -> None:
    with open_recording(uc3m_depth_mcap) as rec:
        full = list(rec.frames())
        stamps = [f.stamp_ns for f in full]
        cuts = [None, stamps[4], stamps[9], None]
        parts = [f for a, b in itertools.pairwise(cuts) for f in rec.frames(a, b)]
        messages = list(rec.messages())
        sliced = [*rec.messages(None, stamps[5]), *rec.messages(stamps[5], None)]
    assert [f.index for f in parts] == [f.index for f in full]
    for a, b in zip(parts, full, strict=True):
        assert a.stamp_ns == b.stamp_ns
        assert (a.rgb is None) == (b.rgb is None)
        assert np.array_equal(a.depth, b.depth, equal_nan=True)
    assert [(m.topic, m.log_time_ns, m.data) for m in sliced] == [
        (m.topic, m.log_time_ns, m.data) for m in messages
    ]


def test_overrides_win_and_unknown_topics_are_named(uc3m_depth_mcap: Path) -> None:
    with open_recording(uc3m_depth_mcap, labels_topic="/camera/user_mask") as rec:
        assert rec.roles["labels"].topic == "/camera/user_mask"
    with pytest.raises(StreamError, match=r"no topic '/nope' for rgb"):
        open_recording(uc3m_depth_mcap, rgb_topic="/nope")
    with pytest.raises(StreamError, match=r"\[/camera/rgb/image_raw\]: cannot use"):
        open_recording(uc3m_depth_mcap, info_topic="/camera/rgb/image_raw")


def test_amber_zstd_messages_decode_to_real_images(shared_data: Path) -> None:
    path = shared_data / "recordings" / "mcap" / "amber_soccer_goal_12.mcap"
    with open_recording(path) as rec:
        assert rec.roles["rgb"].topic == "/camera/image_raw"
        assert rec.roles["rgb"].encoding == "rgb8"
        raws = list(rec.messages())
        assert raws[0].data[:4] == b"\x28\xb5\x2f\xfd"
        rgb = decode_image(rec.decode(raws[0].topic, raws[0].data), raws[0].topic, path)
        with pytest.raises(StreamError, match="no depth stream"):
            next(rec.frames())
    assert rgb.shape == (480, 640, 3) and rgb.std() > 10


@pytest.mark.parametrize(
    "name",
    [
        "mcap/rosbag2_talker.mcap",
        "rosbag2/talker_db3",
        "ros1/example.bag",
        "ros1/example-lz4.bag",
        "ros1/example-bz2.bag",
        "ros1/example-unsorted-chunks.bag",
        "ros1/uc3m_ar_markers.bag",
    ],
)
def test_real_files_without_images_have_no_depth_stream(shared_data: Path, name: str) -> None:
    path = shared_data / "recordings" / name
    with open_recording(path) as rec:
        assert rec.streams and "depth" not in rec.roles
        counts = sum(s.count for s in rec.streams)
        assert counts == sum(1 for _ in rec.messages())
        with pytest.raises(StreamError, match=r"no depth stream"):
            list(rec.frames())


def test_ros1_example_messages_keep_their_definitions(shared_data: Path) -> None:
    with open_recording(shared_data / "recordings" / "ros1" / "example-lz4.bag") as rec:
        first = next(iter(rec.messages()))
    assert first.message_encoding == "ros1" and first.schema_encoding == "ros1msg"
    assert b"\n" in first.schema_data and "/" in first.schema_name


def test_empty_bag_and_wrong_encoding(shared_data: Path) -> None:
    rec_dir = shared_data / "recordings"
    with open_recording(rec_dir / "ros1" / "no-messages.bag") as rec:  # info describes it
        assert not any(s.count for s in rec.streams)
        with pytest.raises(StreamError, match=r"no-messages\.bag: empty recording"):
            next(rec.frames())
    with pytest.raises(RecordingError, match=r"wrong_rmw_mcap: .*wrong_format"):
        open_recording(rec_dir / "rosbag2" / "wrong_rmw_mcap")


def test_truncated_mcap_is_refused(uc3m_depth_mcap: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    data = uc3m_depth_mcap.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(RecordingError, match=r"cut\.mcap: truncated MCAP"):
        open_recording(cut)


def test_not_a_recording_and_missing_path(shared_data: Path, tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match=r"README\.md: not a recording"):
        open_recording(shared_data / "README.md")
    (tmp_path / "empty.mcap").write_bytes(b"")
    with pytest.raises(RecordingError, match="empty file"):
        open_recording(tmp_path / "empty.mcap")
    with pytest.raises(RecordingError, match=r"no metadata\.yaml"):
        open_recording(tmp_path)
    with pytest.raises(FileNotFoundError):
        open_recording(tmp_path / "missing.mcap")


def test_no_camera_info_logs_and_uses_kinect_defaults(
    uc3m_depth_mcap: Path, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    from peoplepose.io.output import AtomicMcapWriter
    from peoplepose.pipeline.ordered import OrderedWriter

    out = tmp_path / "noinfo.mcap"
    with open_recording(uc3m_depth_mcap) as rec, AtomicMcapWriter(out, rec.encoding) as writer:
        ordered = OrderedWriter(writer)
        for message in rec.messages():
            if message.topic != "/camera/depth/camera_info":
                ordered.add_input(message)
        ordered.flush_through(None)
    with caplog.at_level(logging.WARNING), open_recording(out) as rec:
        frame = next(rec.frames())
    assert "no CameraInfo" in caplog.text
    assert (frame.camera.fx, frame.camera.cy) == (525.0, 239.5)


def test_recording_is_read_in_place(uc3m_depth_mcap: Path, tmp_path: Path) -> None:
    copy = tmp_path / "in.mcap"
    shutil.copy(uc3m_depth_mcap, copy)
    before = copy.read_bytes()
    with open_recording(copy) as rec:
        list(rec.frames())
    assert copy.read_bytes() == before


@pytest.mark.parametrize("kind", ["ros1", "ros2-mcap"])
def test_camera_info_that_changes_mid_recording_is_followed(tmp_path: Path, kind: str) -> None:
    from bagmaker import messages, write_bag

    from peoplepose.io.messages.definitions import Encoding

    encoding = Encoding.ROS1 if kind == "ros1" else Encoding.CDR
    items = messages(encoding, "rgb8")
    infos = [msg for topic, _, _, msg in items if topic.endswith("camera_info")]
    field = "K" if encoding is Encoding.ROS1 else "k"
    for info in infos[2:]:
        k = getattr(info, field).copy()
        k[0] = k[4] = 80.0
        setattr(info, field, k)
    path = write_bag(tmp_path / "bag", kind, items=items)
    with open_recording(path) as rec:
        focals = [frame.camera.fx for frame in rec.frames()]
    assert focals == [50.0, 50.0, 80.0, 80.0]


def test_stored_batches_are_the_messages_and_feed_the_same_frames(tmp_path: Path) -> None:
    """``stored`` hands out every stored message once, in log-time order, whole chunks where
    they lie inside the range; frames made from those batches equal frames read alone."""
    from mcap.reader import make_reader

    from peoplepose.synth import write_recording

    path = write_recording(tmp_path / "rec.mcap", frames=8, width=160, height=120)
    with path.open("rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    with open_recording(path) as rec:
        assert rec.copies_chunks
        batches = list(rec.stored())
        messages = [(m.topic, m.log_time_ns, bytes(m.data)) for m in rec.messages()]
        alone = [(f.index, f.stamp_ns, f.depth.tobytes()) for f in rec.frames()]
        fed = [(f.index, f.stamp_ns, f.depth.tobytes()) for f in rec.frames(stored=batches)]
    stored = [(m.topic, m.log_time_ns, bytes(m.data)) for b in batches for m in b.messages]
    assert stored == messages and len(alone) == 8 and fed == alone
    chunks = [b.chunk for b in batches]
    assert all(c is not None for c in chunks) and len(chunks) == len(summary.chunk_indexes)
    assert sum(sum(c.counts.values()) for c in chunks if c is not None) == len(messages)
    with open_recording(path) as rec:
        middle = rec.time_range()[0] + 1
        sliced = list(rec.stored(middle, None))
    assert sliced[0].chunk is None  # the first chunk reaches before the range: not whole
