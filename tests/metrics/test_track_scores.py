"""The summary of a run carries the CLEAR-MOT scores of the tracked methods, and only theirs."""

from __future__ import annotations

import shutil
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from peoplepose.jobs.runner import run
from peoplepose.metrics.tables import read_tables
from peoplepose.metrics.track_scores import tracked_recordings, tracking_scores
from peoplepose.pipeline.settings import RunSettings


def test_tracked_methods_get_the_scores_of_all_their_tables(
    uc3m_depth_mcap: Path, tmp_path: Path
) -> None:
    inputs = tmp_path / "in"
    inputs.mkdir()
    first = shutil.copy(uc3m_depth_mcap, inputs / "first.mcap")
    second = shutil.copy(uc3m_depth_mcap, inputs / "second.mcap")
    out = tmp_path / "out"
    settings = RunSettings(detectors=("fusion", "ppm"))
    result = run([Path(first), Path(second)], out, settings, jobs=1, quiet=True, report=False)
    assert not result.failures
    detections = read_tables(out, "detections")
    assert tracked_recordings(detections) == {"first", "second"}
    expected = tracking_scores(
        read_tables(out, "frames"), detections, read_tables(out, "truth"), settings.gate_m
    )
    rows = {
        (r["recording"], r["method"]): r for r in pq.read_table(out / "summary.parquet").to_pylist()
    }
    for stem in ("first", "second"):
        scores = expected[(stem, "fusion")]
        assert 0.0 < scores.mota <= 1.0
        assert rows[(stem, "fusion")]["mota"] == pytest.approx(scores.mota)
        assert rows[(stem, "fusion")]["idf1"] == pytest.approx(scores.idf1)
        assert rows[(stem, "ppm")]["mota"] is None
