"""A run over a recording with tf: the frames table and the report say which floors came from it."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pyarrow.parquet as pq

from peoplepose.cli import main
from peoplepose.synth import write_recording


def test_the_frames_table_and_report_show_the_floors_from_tf(tmp_path: Path) -> None:
    rec = write_recording(
        tmp_path / "hall.mcap", "hall", frames=3, seed=2, width=160, height=120, tf=True
    )
    out = tmp_path / "out"
    args = ["run", str(rec), "--out", str(out), "--jobs", "1", "--quiet"]
    assert main([*args, "--detectors", "tabletop,fusion"]) == 0
    rows = pq.read_table(out / "frames" / "hall.parquet").to_pylist()
    floors = Counter((r["method"], r["floor"]) for r in rows)
    assert floors[("fusion", "tf")] == 3
    assert floors[("tabletop", "tf")] == 0  # the paper's fit unless floor_from_tf is set
    text = (out / "report.md").read_text()
    assert "| tf | 0 | 3 |" in text  # columns: tabletop, fusion
