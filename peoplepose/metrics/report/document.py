"""The run report: DIR/report.md and DIR/figures/*.png, built from the tables (and output MCAPs)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.assignment import DEFAULT_GATE_M, match
from peoplepose.atomicfile import atomic_path
from peoplepose.metrics.report.figures import (
    accuracy_chart,
    birdseye_figure,
)
from peoplepose.metrics.report.overlays import frames_overlay
from peoplepose.metrics.report.sections import (
    floor_section,
    methods_of,
    people_section,
    review_section,
    status_lines,
    tracks_section,
)
from peoplepose.metrics.report.text import markdown_table, narrative, paper_table
from peoplepose.metrics.report.unlabelled import unlabelled_recordings
from peoplepose.metrics.tables import ALL, TABLE_SCHEMAS, method_key, read_table, read_tables

log = logging.getLogger(__name__)
Row = dict[str, Any]


def _paired(
    detections: pa.Table, truth: pa.Table, scored: set[int], method: str, gate_m: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int8]]:
    """Positions of one method's detections, each 1 paired, 0 unpaired, -1 on unscored frames."""
    mine = detections.filter(pc.equal(detections["method"], method))
    points = np.stack([mine[c].to_numpy() for c in ("x", "y", "z")], axis=1).reshape(-1, 3)
    det_frames = mine["frame_index"].to_numpy()
    truth_points = np.stack([truth[c].to_numpy() for c in ("x", "y", "z")], axis=1).reshape(-1, 3)
    truth_frames = truth["frame_index"].to_numpy()
    state = np.full(len(points), -1, np.int8)
    for frame in np.unique(det_frames):
        if int(frame) not in scored:
            continue
        rows = np.flatnonzero(det_frames == frame)
        result = match(truth_points[truth_frames == frame], points[rows], gate_m)
        state[rows] = 0
        state[rows[result.pairs[:, 1]]] = 1
    return points.astype(np.float64), state


def _birdseye(
    out_dir: Path,
    stem: str,
    frames: pa.Table,
    detections: pa.Table,
    truth: pa.Table,
    methods: list[str],
    gate_m: float,
) -> str:
    shown = {}
    for method in methods:
        mine = frames.filter(pc.and_(pc.equal(frames["method"], method), pc.is_valid(frames["tp"])))
        scored = set(mine["frame_index"].to_pylist())
        shown[method] = _paired(detections, truth, scored, method, gate_m)
    truth_points = np.stack([truth[c].to_numpy() for c in ("x", "y", "z")], 1).reshape(-1, 3)
    path = out_dir / "figures" / f"{stem}_birdseye.png"
    title = f"{stem}: top view of every frame (gate {gate_m:g} m)"
    birdseye_figure(truth_points.astype(np.float64), shown, path, title)
    return f"![{stem}: top view of positions against the truth](figures/{path.name})"


def _of(table: pa.Table, column: str, value: str) -> pa.Table:
    return table.filter(pc.equal(table[column], value))


def _read_optional(path: Path, kind: str) -> pa.Table:
    """A table of the run that a run made before it existed may lack: empty then."""
    return read_table(path, kind) if path.is_file() else TABLE_SCHEMAS[kind].empty_table()


def write_report(out_dir: Path) -> Path:
    """Write DIR/report.md and DIR/figures/*.png from DIR's tables and output MCAPs.

    Raises FileNotFoundError when DIR has no summary.parquet, what ``read_table`` raises for a
    table of DIR, and OutputError when report.md cannot be written; an output MCAP that is
    missing or unreadable only leaves its frame images out of the report.
    """
    out_dir = Path(out_dir)
    summary = read_table(out_dir / "summary.parquet", "summary")
    agreement = _read_optional(out_dir / "agreement.parquet", "agreement")
    frames = read_tables(out_dir, "frames")
    detections = read_tables(out_dir, "detections")
    truth = read_tables(out_dir, "truth")
    rows = summary.to_pylist()
    overall = sorted(
        (r for r in rows if r["recording"] == ALL), key=lambda r: method_key(r["method"])
    )
    recordings = sorted({r["recording"] for r in rows if r["recording"] != ALL})
    unlabelled = unlabelled_recordings(rows)
    methods = [r["method"] for r in overall]
    gates = {r["gate_m"] for r in rows if r["gate_m"] is not None}
    gate_m = gates.pop() if len(gates) == 1 else DEFAULT_GATE_M
    sources = sorted({r["truth_source"] for r in overall if r["truth_source"]})
    total_frames = len(
        set(zip(frames["recording"].to_pylist(), frames["frame_index"].to_pylist(), strict=True))
    )
    lines = [
        "# peoplepose report",
        "",
        *status_lines(out_dir, rows),
        "",
        f"{len(recordings)} recording(s), {total_frames} frames, {len(methods)} detector(s); "
        f"matching gate {gate_m:g} m; truth from {', '.join(sources) or 'nowhere (no labels)'}"
        f"{f'; {len(unlabelled)} recording(s) without labels' if unlabelled and sources else ''}.",
        "Accuracy = (TP + TN) / (TP + TN + FP + FN), hit rate = TP / (TP + FN), as in Ramey et "
        "al. (2017); a frame with no people and no detections is one TN; frames a detector could "
        "not run on are not counted.",
        "",
    ]
    scored = any(r["frames_scored"] for r in overall)
    if scored or not unlabelled:
        lines += [
            "## All recordings",
            "",
            markdown_table(paper_table(overall, paper=True)) if overall else "_No detector ran._",
            "",
        ]
    if overall and scored:
        chart = accuracy_chart(
            methods,
            [r["accuracy"] for r in overall],
            [r["hit_rate"] for r in overall],
            out_dir / "figures" / "accuracy.png",
            "Accuracy and hit rate per detector, all recordings",
        )
        lines += [f"![Accuracy and hit rate per detector](figures/{chart.name})", ""]
    if unlabelled:
        lines += [f"## Without labels ({len(unlabelled)} recording(s))", ""]
        lines += people_section(rows, agreement, unlabelled)
    if overall:
        lines += ["## Detectors", ""]
        for row in overall:
            mine = [r for r in rows if r["method"] == row["method"] and r["recording"] != ALL]
            lines += [narrative(row["method"], row, mine), ""]
    lines += ["## Recordings", ""]
    for stem in recordings:
        lines += _recording(out_dir, stem, rows, agreement, frames, detections, truth, gate_m)
    return _write_text(out_dir / "report.md", "\n".join(lines))


def _recording(
    out_dir: Path,
    stem: str,
    rows: Sequence[Row],
    agreement: pa.Table,
    frames: pa.Table,
    detections: pa.Table,
    truth: pa.Table,
    gate_m: float,
) -> list[str]:
    mine = [r for r in rows if r["recording"] == stem]
    lines = [f"### {stem}", ""]
    bad = {(r["status"], r["error"]) for r in mine if r["status"] != "ok"}
    lines += [f"Status: **{s}**{'' if e is None else f' — {e}'}" for s, e in sorted(bad, key=str)]
    labelled = any(r["truth_source"] for r in mine)
    lines += ["", markdown_table(paper_table(mine)), ""] if labelled else [""]
    ran = methods_of(mine)
    if ran and not labelled:
        lines += people_section(mine, agreement, [stem])
    rec_frames = _of(frames, "recording", stem)
    if not (rec_frames.num_rows and ran):
        return lines
    rec_detections = _of(detections, "recording", stem)
    lines += [frames_overlay(out_dir, stem, rec_frames, ran), ""]
    lines += floor_section(rec_frames, ran)
    if labelled:
        rec_truth = _of(truth, "recording", stem)
        birdseye = _birdseye(out_dir, stem, rec_frames, rec_detections, rec_truth, ran, gate_m)
        lines += [birdseye, ""]
    lines += tracks_section(out_dir, stem, rec_frames, rec_detections, ran)
    review = out_dir / "review" / f"{stem}.parquet"
    if review.is_file():
        lines += review_section(out_dir, stem, read_table(review, "review"), rec_frames, ran)
    return lines


def _write_text(path: Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
