"""`peoplepose run` end to end on the real UC3M frames: MCAP channels, tables, report agree."""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from peoplepose.cli import main
from peoplepose.commands.verify import verify
from peoplepose.metrics.tables import ALL

METHODS = ("face", "hog", "multimask", "ppm", "tabletop")
COUNTS = ("tp", "tn", "fp", "fn")


def decoded(path: Path) -> Iterator[tuple[str, Any]]:
    """(topic, decoded ROS 2 message) for every message of an MCAP, decoded by mcap_ros2."""
    with path.open("rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for _, channel, _, message in reader.iter_decoded_messages():
            yield channel.topic, message


@pytest.fixture(scope="module")
def run_dir(uc3m_depth_mcap: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "out"
    status = main(
        [
            "run",
            str(uc3m_depth_mcap),
            "--out",
            str(out),
            "--jobs",
            "1",
            "--quiet",
            "--detectors",
            ",".join(METHODS),
        ]
    )
    assert status == 0
    return out


def test_run_writes_every_output_file(run_dir: Path) -> None:
    stem = "uc3m_depth"
    for path in (
        f"{stem}.mcap",
        f"detections/{stem}.parquet",
        f"frames/{stem}.parquet",
        "summary.parquet",
        "report.md",
        "figures/accuracy.png",
        f"figures/{stem}_frames.png",
        f"figures/{stem}_birdseye.png",
    ):
        assert (run_dir / path).is_file(), path
    assert not list(run_dir.rglob("*.tmp"))


def test_output_mcap_keeps_the_input_and_adds_one_list_per_frame(
    run_dir: Path, uc3m_depth_mcap: Path
) -> None:
    assert verify(uc3m_depth_mcap, run_dir / "uc3m_depth.mcap") == []
    lists: dict[str, int] = defaultdict(int)
    notes: dict[str, int] = defaultdict(int)
    scenes: dict[str, int] = defaultdict(int)
    for topic, message in decoded(run_dir / "uc3m_depth.mcap"):
        if topic.endswith("/annotations"):
            notes[topic.split("/")[2]] += 1
            assert len(message.texts) == len(message.circles)
        elif topic.endswith("/scene"):
            scenes[topic.split("/")[2]] += 1
            assert len(message.deletions) == 1
        elif topic.startswith("/people/"):
            assert message.method == topic.split("/")[2]
            lists[topic.split("/")[2]] += 1
    assert dict(lists) == dict.fromkeys(METHODS, 14)
    assert dict(notes) == dict.fromkeys(METHODS, 14)
    assert dict(scenes) == dict.fromkeys(METHODS, 14)


def test_every_detection_row_is_a_pose_in_the_mcap(run_dir: Path) -> None:
    poses = {}
    for topic, message in decoded(run_dir / "uc3m_depth.mcap"):
        if topic.startswith("/people/") and not topic.endswith(("/annotations", "/scene")):
            stamp = message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
            for index, pose in enumerate(message.poses):
                position = pose.pose.position
                poses[(message.method, stamp, index)] = (position.x, position.y, position.z)
    rows = pq.read_table(run_dir / "detections" / "uc3m_depth.parquet").to_pylist()
    assert rows, "the detectors found somebody in 14 real frames"
    assert len(rows) == len(poses)
    for row in rows:
        expected = poses[(row["method"], row["stamp_ns"], row["person_index"])]
        np.testing.assert_allclose((row["x"], row["y"], row["z"]), expected, atol=1e-9)
        assert json.loads(row["attributes"]) is not None


def test_summary_counts_are_the_sums_over_frames(run_dir: Path) -> None:
    frames = pq.read_table(run_dir / "frames" / "uc3m_depth.parquet")
    summary = pq.read_table(run_dir / "summary.parquet").to_pylist()
    for method in METHODS:
        mine = frames.filter(pc.equal(frames["method"], method))
        row = next(r for r in summary if r["recording"] == "uc3m_depth" and r["method"] == method)
        total = next(r for r in summary if r["recording"] == ALL and r["method"] == method)
        for count in COUNTS:
            assert row[count] == pc.sum(mine[count]).as_py() == total[count]
        assert row["frames"] == 14


def test_multimask_scores_its_own_labels_perfectly(run_dir: Path) -> None:
    summary = pq.read_table(run_dir / "summary.parquet").to_pylist()
    row = next(r for r in summary if r["recording"] == ALL and r["method"] == "multimask")
    assert row["fp"] == 0
    assert row["fn"] == 0
    assert row["tp"] == 13


def test_detectors_that_need_rgb_are_not_run_on_depth_only_frames(run_dir: Path) -> None:
    frames = pq.read_table(run_dir / "frames" / "uc3m_depth.parquet").to_pylist()
    face = [r for r in frames if r["method"] == "face"]
    assert sum(not r["available"] for r in face) == 2
    assert all(r["tp"] is None for r in face if not r["available"])


def test_report_has_the_paper_table_and_its_figures(run_dir: Path) -> None:
    text = (run_dir / "report.md").read_text()
    for label in ("TP", "TN", "FP", "FN", "Accuracy", "Hit rate"):
        assert label in text
    for method in METHODS:
        assert method in text
    for figure in (run_dir / "figures").glob("*.png"):
        assert f"figures/{figure.name}" in text


def test_report_command_rebuilds_the_report(run_dir: Path) -> None:
    (run_dir / "report.md").unlink()
    assert main(["report", str(run_dir)]) == 0
    assert "Accuracy" in (run_dir / "report.md").read_text()


def test_gate_changes_the_scores(uc3m_depth_mcap: Path, tmp_path: Path) -> None:
    tight, loose = tmp_path / "tight", tmp_path / "loose"
    for out, gate in ((tight, "0.01"), (loose, "inf")):
        argv = ["run", str(uc3m_depth_mcap), "--out", str(out), "--jobs", "1", "--quiet"]
        assert main([*argv, "--detectors", "ppm", "--gate-m", gate]) == 0

    def tp(folder: Path) -> int:
        rows = pq.read_table(folder / "summary.parquet").to_pylist()
        return int(next(r["tp"] for r in rows if r["recording"] == ALL))

    assert tp(tight) < tp(loose)


def test_run_on_a_file_with_no_depth_fails_cleanly(
    shared_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    talker = shared_data / "recordings" / "mcap" / "rosbag2_talker.mcap"
    assert main(["run", str(talker), "--out", str(tmp_path / "out"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "rosbag2_talker" in err
    assert "depth" in err
    assert not (tmp_path / "out" / "rosbag2_talker.mcap").exists()


def test_frames_and_report_say_how_each_detector_got_the_floor(run_dir: Path) -> None:
    frames = pq.read_table(next((run_dir / "frames").glob("*.parquet"))).to_pylist()
    floors: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for row in frames:
        if row["floor"] is not None:
            floors[row["method"]][row["floor"]] += 1
    assert set(floors) == {"ppm", "tabletop"}  # the detectors of METHODS that fit a floor
    assert {kind for kinds in floors.values() for kind in kinds} <= {"fitted", "carried", "none"}
    assert all(row["floor"] is None for row in frames if row["method"] == "multimask")
    text = (run_dir / "report.md").read_text()
    assert "How each detector got the floor:" in text
    used = [m for m in METHODS if m in floors]
    for kind in ("fitted", "carried", "none"):
        cells = " | ".join(str(floors[m].get(kind, 0)) for m in used)
        assert f"| {kind} | {cells} |" in text
