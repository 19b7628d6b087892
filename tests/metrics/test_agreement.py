"""Agreement between detectors: the vectorised pairing equals ``match`` run frame by frame."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pyarrow as pa
import pytest

from peoplepose.assignment import match
from peoplepose.metrics.agreement import agreement_table, confirmations

METHODS = ("tabletop", "ppm", "hog", "fusion")


def _tables(seed: int, frames: int = 300) -> tuple[pa.Table, pa.Table]:
    """Detections crowded enough that many frames offer a choice of pairs."""
    rng = np.random.default_rng(seed)
    rows: dict[str, list[object]] = defaultdict(list)
    ran: dict[str, list[object]] = defaultdict(list)
    for index in range(frames):
        recording = f"r{index % 2}"
        for method in METHODS:
            available = bool(rng.random() > 0.1)
            ran["recording"].append(recording)
            ran["frame_index"].append(index)
            ran["method"].append(method)
            ran["available"].append(available)
            for _ in range(int(rng.integers(0, 4)) if available else 0):
                rows["recording"].append(recording)
                rows["frame_index"].append(index)
                rows["method"].append(method)
                for axis, spread in (("x", 0.5), ("y", 0.2), ("z", 0.4)):
                    rows[axis].append(float(rng.normal(3.0 if axis == "z" else 0.0, spread)))
    return pa.table(dict(rows)), pa.table(dict(ran))


def _by_match(detections: pa.Table, frames: pa.Table, gate_m: float) -> dict[tuple[str, ...], int]:
    """Confirmed counts per (recording, method, other), from ``match`` on every frame."""
    ran = {
        (r["recording"], r["frame_index"], r["method"])
        for r in frames.to_pylist()
        if r["available"]
    }
    points: dict[tuple[str, int, str], list[tuple[float, float, float]]] = defaultdict(list)
    for r in detections.to_pylist():
        points[(r["recording"], r["frame_index"], r["method"])].append((r["x"], r["y"], r["z"]))
    counts: dict[tuple[str, ...], int] = defaultdict(int)
    for recording, index, method in ran:
        for other in METHODS:
            if other != method and (recording, index, other) in ran:
                mine = points.get((recording, index, method), [])
                theirs = points.get((recording, index, other), [])
                paired = len(match(mine, theirs, gate_m).pairs)
                counts[(recording, method, other)] += paired
    return counts


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_confirmed_counts_equal_match_frame_by_frame(seed: int) -> None:
    detections, frames = _tables(seed)
    found = confirmations(detections, frames, 0.5)
    expected = _by_match(detections, frames, 0.5)
    assert {k: v[1] for k, v in found.pairs.items() if v[1]} == {
        k: v for k, v in expected.items() if v
    }
    assert sum(expected.values()) > 100


def test_agreement_table_shares_and_all_rows() -> None:
    detections, frames = _tables(3, frames=60)
    table = agreement_table(confirmations(detections, frames, 0.5)).to_pylist()
    everything = [r for r in table if r["recording"] == "ALL"]
    assert len(everything) == len(METHODS) * (len(METHODS) - 1)
    for row in everything:
        parts = [r for r in table if (r["method"], r["other"]) == (row["method"], row["other"])]
        assert row["confirmed"] == sum(r["confirmed"] for r in parts if r is not row)
        assert row["share"] == pytest.approx(row["confirmed"] / row["detections"])
