"""Run settings: validation and a fingerprint that follows every setting."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from peoplepose.errors import ParameterError
from peoplepose.pipeline.settings import RunSettings, source_digest


@pytest.mark.parametrize("gate", [0.0, -1.0, math.nan])
def test_bad_gate_is_refused_by_name(gate: float) -> None:
    with pytest.raises(ParameterError, match="gate_m"):
        RunSettings(gate_m=gate)


def test_infinite_gate_is_allowed() -> None:
    assert RunSettings(gate_m=math.inf).gate_m == math.inf


def test_fingerprint_changes_with_parameters_and_detectors() -> None:
    base = RunSettings()
    assert base.fingerprint() == RunSettings().fingerprint()
    assert base.fingerprint() != RunSettings(detectors=("ppm",)).fingerprint()
    tuned = RunSettings(params={"tabletop": {"max_depth_m": 4.0}})
    assert base.fingerprint() != tuned.fingerprint()
    assert base.fingerprint() != RunSettings(gate_m=0.3).fingerprint()


def _package(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_source_digest_follows_the_code(tmp_path: Path) -> None:
    """Another version of the code (a changed, added or moved module) gives another digest, so
    a rerun after an upgrade redoes the outputs; files other than Python sources do not count."""
    files = {"a.py": "X = 1\n", "sub/b.py": "Y = 2\n"}
    base = source_digest(_package(tmp_path / "base", files))
    assert source_digest(_package(tmp_path / "same", files)) == base
    assert source_digest(_package(tmp_path / "edited", {**files, "a.py": "X = 3\n"})) != base
    assert source_digest(_package(tmp_path / "added", {**files, "c.py": ""})) != base
    moved = {"a.py": "X = 1\n", "b.py": "Y = 2\n"}
    assert source_digest(_package(tmp_path / "moved", moved)) != base
    assert source_digest(_package(tmp_path / "notes", {**files, "README.txt": "x"})) == base
