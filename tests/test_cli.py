"""`peoplepose info` and `peoplepose import uc3m` through the CLI, on real data."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from peoplepose.cli import main
from peoplepose.io.importers import read_camera_info
from peoplepose.io.recording import open_recording

RECORDINGS = [
    "mcap/amber_soccer_goal_12.mcap",
    "mcap/rosbag2_talker.mcap",
    "rosbag2/talker_db3",
    "rosbag2/wrong_rmw_mcap",
    "ros1/example.bag",
    "ros1/example-lz4.bag",
    "ros1/example-bz2.bag",
    "ros1/example-unsorted-chunks.bag",
    "ros1/no-messages.bag",
    "ros1/uc3m_ar_markers.bag",
]
FAILING = {"rosbag2/wrong_rmw_mcap": "wrong_format"}


def test_info_on_an_import(uc3m_depth_mcap: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", str(uc3m_depth_mcap)]) == 0
    out = capsys.readouterr().out
    assert "/camera/depth/image" in out and "32FC1" in out and "depth" in out
    assert "frames     14, sync tolerance 100.0 ms" in out


@pytest.mark.parametrize("name", RECORDINGS)
def test_info_on_every_real_recording(
    shared_data: Path, name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["info", str(shared_data / "recordings" / name)])
    captured = capsys.readouterr()
    if name in FAILING:
        assert code == 1
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("ERROR: ") and FAILING[name] in lines[0]
        assert Path(name).name in lines[0]
    else:
        assert code == 0 and "Traceback" not in captured.err
        assert "topic" in captured.out and "duration" in captured.out
        if name == "ros1/no-messages.bag":
            assert "frames     none: the recording holds no messages" in captured.out


def test_import_with_camera_info_then_info(
    shared_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "h.mcap"
    calib = shared_data / "uc3m" / "calib" / "A00365A10630110A_depth.yaml"
    argv = ["import", "uc3m", str(shared_data / "uc3m" / "height"), str(out), "--fps", "10"]
    assert main([*argv, "--camera-info", str(calib)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    info = read_camera_info(calib)
    with open_recording(out) as rec:
        frames = list(rec.frames())
        assert rec.tolerance_ns == 50_000_000
    assert len(frames) == 14 and np.diff([f.stamp_ns for f in frames]).tolist() == [10**8] * 13
    assert (frames[0].camera.fx, frames[0].camera.cx) == (info["k"][0], info["k"][2])


def test_import_errors_leave_no_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x.mcap"
    assert main(["import", "uc3m", str(tmp_path), str(out)]) == 1
    assert "no <name>_depth.png frames" in capsys.readouterr().err
    assert main(["import", "uc3m", str(tmp_path / "nope"), str(out)]) == 1
    assert "no such file or directory" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_truncated_file_via_subprocess(uc3m_depth_mcap: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(uc3m_depth_mcap.read_bytes()[:5000])
    run = subprocess.run(
        [sys.executable, "-m", "peoplepose", "info", str(cut)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert run.returncode == 1
    assert (
        run.stderr.strip()
        == f"ERROR: {cut}: truncated MCAP: the file does not end in the MCAP magic"
    )
