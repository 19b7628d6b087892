"""Run settings: validation and a fingerprint that follows every setting."""

from __future__ import annotations

import math

import pytest

from peoplepose.errors import ParameterError
from peoplepose.pipeline.settings import RunSettings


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
