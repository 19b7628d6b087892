"""What the report says of recordings without truth: people found, and how far detectors agree."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Collection, Sequence
from typing import Any

import pyarrow as pa

from peoplepose.metrics.report.cells import count_cell, number_cell, percent_cell
from peoplepose.metrics.tables import method_key

Row = dict[str, Any]


def unlabelled_recordings(summary_rows: Sequence[Row]) -> list[str]:
    """The recordings that ran and had no truth on any frame."""
    labelled = {r["recording"] for r in summary_rows if r["truth_source"]}
    ran = {r["recording"] for r in summary_rows if r["frames_run"] > 0}
    return sorted(ran - labelled - {"ALL"})


def people_rows(summary_rows: Sequence[Row], recordings: Collection[str]) -> list[Row]:
    """Per method, the people counts of ``recordings`` added up (one row per method)."""
    merged: dict[str, Row] = {}
    for row in summary_rows:
        if row["recording"] not in recordings or not row["frames"]:
            continue
        into = merged.setdefault(
            row["method"],
            {"method": row["method"], "frames": 0, "frames_run": 0, "runtime_ms": 0.0}
            | {"people": 0, "frames_with_people": 0, "people_max": None}
            | {"confidence_sum": 0.0, "confirmed": 0},
        )
        for key in ("frames", "frames_run", "runtime_ms", "people", "frames_with_people"):
            into[key] += row[key]
        into["confirmed"] += row["confirmed"]
        into["confidence_sum"] += (row["mean_confidence"] or 0.0) * row["people"]
        if row["people_max"] is not None:
            into["people_max"] = max(into["people_max"] or 0, row["people_max"])
    for row in merged.values():
        people, run = row["people"], row["frames_run"]
        row["people_per_frame"] = people / run if run else None
        row["mean_confidence"] = row["confidence_sum"] / people if people else None
        row["agreement"] = row["confirmed"] / people if people else None
        row["fps"] = run / (row["runtime_ms"] / 1000.0) if row["runtime_ms"] else None
    return sorted(merged.values(), key=lambda r: method_key(r["method"]))


PEOPLE_LINES: list[tuple[str, Any]] = [
    ("People found", lambda r: count_cell(r["people"])),
    ("Frames with people", lambda r: count_cell(r["frames_with_people"])),
    ("People per frame, mean", lambda r: number_cell(r["people_per_frame"], 2)),
    ("People per frame, max", lambda r: count_cell(r["people_max"])),
    ("Mean confidence", lambda r: number_cell(r["mean_confidence"], 2)),
    ("Confirmed by another %", lambda r: percent_cell(r["agreement"])),
    ("fps", lambda r: number_cell(r["fps"], 1)),
    ("Frames run / all", lambda r: f"{r['frames_run']} / {r['frames']}"),
]


def people_table(rows: Sequence[Row]) -> list[list[str]]:
    """A header of methods, then one line per people measure."""
    lines = [["", *(r["method"] for r in rows)]]
    return lines + [[name, *(cell(r) for r in rows)] for name, cell in PEOPLE_LINES]


def agreement_table(agreement: pa.Table, recordings: Collection[str]) -> list[list[str]]:
    """Detector by detector: the share (%) of the row's detections that the column's detector
    confirms within the gate, over ``recordings`` (frames where both ran)."""
    counts: dict[tuple[str, str], list[int]] = defaultdict(lambda: [0, 0])
    for row in agreement.to_pylist():
        if row["recording"] in recordings:
            pair = counts[(row["method"], row["other"])]
            pair[0] += row["detections"]
            pair[1] += row["confirmed"]
    methods = sorted({m for pair in counts for m in pair}, key=method_key)
    lines = [["confirmed by →", *methods]]
    for method in methods:
        cells = []
        for other in methods:
            detections, confirmed = counts.get((method, other), (0, 0))
            cells.append(
                "·"
                if other == method
                else percent_cell(confirmed / detections if detections else None)
            )
        lines.append([method, *cells])
    return lines
