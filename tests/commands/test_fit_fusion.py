"""fit-fusion: reliabilities from a run's summary table, written as TOML --config reads."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from peoplepose.cli import main
from peoplepose.commands.fit_fusion import fit_reliabilities
from peoplepose.errors import RecordingError


def _summary(run: Path, rows: list[dict[str, object]]) -> None:
    run.mkdir(exist_ok=True)
    pq.write_table(pa.Table.from_pylist(rows), run / "summary.parquet")


def test_fit_fusion_writes_precisions_as_reliabilities(tmp_path: Path) -> None:
    _summary(
        tmp_path / "run",
        [
            {"recording": "ALL", "method": "tabletop", "precision": 0.42, "tp": 10, "fp": 14},
            {"recording": "ALL", "method": "ppm", "precision": 0.9, "tp": 9, "fp": 1},
            {"recording": "a", "method": "ppm", "precision": 0.1, "tp": 1, "fp": 9},
            {"recording": "ALL", "method": "fusion", "precision": 1.0, "tp": 9, "fp": 0},
        ],
    )
    out = tmp_path / "params.toml"
    assert main(["fit-fusion", str(tmp_path / "run"), "--out", str(out)]) == 0
    fitted = tomllib.loads(out.read_text())["detectors"]["fusion"]
    assert fitted == {"rel_ppm": 0.9, "rel_tabletop": 0.42}


def test_fit_fusion_needs_a_labelled_run(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        fit_reliabilities(tmp_path)
    _summary(
        tmp_path, [{"recording": "ALL", "method": "ppm", "precision": None, "tp": None, "fp": None}]
    )
    with pytest.raises(RecordingError, match="no scored rows"):
        fit_reliabilities(tmp_path)
