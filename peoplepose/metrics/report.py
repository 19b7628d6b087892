"""The run report: DIR/report.md and DIR/figures/*.png, built from the tables (and output MCAPs)."""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.assignment import DEFAULT_GATE_M, match
from peoplepose.atomicfile import atomic_path
from peoplepose.errors import PeopleposeError
from peoplepose.metrics.figures import (
    PAPER_ACCURACY,
    accuracy_chart,
    birdseye_figure,
    frames_figure,
)
from peoplepose.metrics.snapshots import read_snapshots
from peoplepose.metrics.tables import ALL, method_key, read_table, read_tables

log = logging.getLogger(__name__)
Row = dict[str, Any]
SNAPSHOT_FRAMES = 3


def _count(value: int | None) -> str:
    return "–" if value is None else str(value)


def _percent(value: float | None) -> str:
    return "–" if value is None else f"{100.0 * value:.1f}"


def _number(value: float | None, digits: int) -> str:
    return "–" if value is None or math.isnan(value) else f"{value:.{digits}f}"


TABLE_ROWS: list[tuple[str, Any]] = [
    ("TP", lambda r: _count(r["tp"])),
    ("TN", lambda r: _count(r["tn"])),
    ("FP", lambda r: _count(r["fp"])),
    ("FN", lambda r: _count(r["fn"])),
    ("Accuracy %", lambda r: _percent(r["accuracy"])),
    ("Hit rate %", lambda r: _percent(r["hit_rate"])),
    ("Precision %", lambda r: _percent(r["precision"])),
    ("Recall %", lambda r: _percent(r["recall"])),
    ("F1 %", lambda r: _percent(r["f1"])),
    ("Mean error (m)", lambda r: _number(r["mean_error_m"], 3)),
    ("fps", lambda r: _number(r["fps"], 1)),
    (
        "Frames scored / run / all",
        lambda r: f"{r['frames_scored']} / {r['frames_run']} / {r['frames']}",
    ),
]


TRACKING_ROWS: list[tuple[str, Any]] = [
    ("MOTA %", lambda r: _percent(r["mota"])),
    ("MOTP (m)", lambda r: _number(r["motp_m"], 3)),
    ("ID switches", lambda r: _count(r["id_switches"])),
    ("IDF1 %", lambda r: _percent(r["idf1"])),
]


def paper_table(rows: Sequence[Row], paper: bool = False) -> list[list[str]]:
    """The paper's layout: a header of methods, then one line per measure.

    The tracking lines (CLEAR-MOT) follow when any method has tracks.
    """
    ordered = sorted(rows, key=lambda r: method_key(r["method"]))
    lines = [["", *(r["method"] for r in ordered)]]
    lines += [[name, *(cell(r) for r in ordered)] for name, cell in TABLE_ROWS]
    if any(r.get("mota") is not None for r in ordered):
        lines += [[name, *(cell(r) for r in ordered)] for name, cell in TRACKING_ROWS]
    if paper:
        cells = [_number(PAPER_ACCURACY.get(r["method"]), 1) for r in ordered]
        lines.append(["Paper accuracy % (Table 2)", *cells])
    return lines


def markdown_table(lines: list[list[str]]) -> str:
    """Lines of cells as a GitHub markdown table."""
    header, *body = lines
    out = ["| " + " | ".join(header) + " |", "|---" + "|---:" * (len(header) - 1) + "|"]
    out += ["| " + " | ".join(cells) + " |" for cells in body]
    return "\n".join(out)


def text_table(lines: list[list[str]]) -> str:
    """Lines of cells as an aligned plain-text table."""
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    return "\n".join(
        "  ".join(
            cell.ljust(w) if i == 0 else cell.rjust(w)
            for i, (cell, w) in enumerate(zip(line, widths, strict=True))
        )
        for line in lines
    )


def format_summary(summary: pa.Table) -> str:
    """The ALL rows of a summary table in the paper's layout, for the terminal."""
    rows = [r for r in summary.to_pylist() if r["recording"] == ALL]
    if not rows:
        return "no detector ran"
    failed = sorted(
        {
            r["recording"]
            for r in summary.to_pylist()
            if r["recording"] != ALL and r["status"] != "ok"
        }
    )
    text = text_table(paper_table(rows))
    return text + (f"\nnot ok: {', '.join(failed)}" if failed else "")


def _share(value: float | None) -> str:
    return "n/a" if value is None else f"{100.0 * value:.1f} %"


def narrative(method: str, overall: Row, per_recording: Sequence[Row]) -> str:
    """A short paragraph on one detector from its numbers."""
    parts = [f"**{method}** ran on {overall['frames_run']} of {overall['frames']} frames"]
    if overall["fps"] is not None:
        parts[0] += f" at {overall['fps']:.1f} fps"
    not_run = overall["frames"] - overall["frames_run"]
    if not_run:
        parts.append(f"it could not run on {not_run} (a stream it needs was missing, or it failed)")
    if overall["frames_scored"] == 0:
        parts.append("no frame had truth, so it is not scored")
        return "; ".join(parts) + "."
    people = overall["tp"] + overall["fn"]
    parts.append(
        f"over {overall['frames_scored']} scored frames it found {overall['tp']} of {people} "
        f"people (hit rate {_share(overall['hit_rate'])}) with {overall['fp']} false detection(s) "
        f"(precision {_share(overall['precision'])}), accuracy {_share(overall['accuracy'])}"
    )
    if overall["mean_error_m"] is not None:
        parts[-1] += f", mean 3-D error {overall['mean_error_m']:.2f} m"
    text = "; ".join(parts) + "."
    scored = [r for r in per_recording if r["frames_scored"] > 0 and r["accuracy"] is not None]
    best = max(scored, key=lambda r: r["accuracy"], default=None)
    worst = min(scored, key=lambda r: r["accuracy"], default=None)
    if best is not None and worst is not None and best["accuracy"] > worst["accuracy"]:
        text += (
            f" It worked best on `{best['recording']}` ({_share(best['accuracy'])}) and "
            f"worst on `{worst['recording']}` ({_share(worst['accuracy'])})."
        )
    if overall["fp"] == 0 and overall["fn"] == 0:
        text += " It made no mistake."
    elif len(scored) > 1:
        misses = max(scored, key=lambda r: r["fn"])
        alarms = max(scored, key=lambda r: r["fp"])
        if misses["fn"]:
            text += f" Most misses (FN {misses['fn']}) on `{misses['recording']}`."
        if alarms["fp"]:
            text += f" Most false alarms (FP {alarms['fp']}) on `{alarms['recording']}`."
    precision, recall = overall["precision"] or 0.0, overall["recall"] or 0.0
    if precision >= 0.8 and recall < 0.5:
        text += " It is cautious: what it reports is mostly right, but it misses most people."
    elif recall >= 0.8 and precision < 0.5:
        text += " It is eager: it finds most people but reports many that are not there."
    failures = [r for r in per_recording if r["error"] and r["status"] != "failed"]
    for row in failures[:2]:
        text += f" `{row['recording']}`: {row['status']}, {row['error']}."
    return text


def _pick_frames(frames: pa.Table) -> list[tuple[int, int]]:
    """Up to three telling frames (most misses, most false alarms, most people), then spread."""
    by_frame: dict[tuple[int, int], list[int]] = {}
    for row in frames.filter(frames["available"]).to_pylist():
        key = (row["frame_index"], row["stamp_ns"])
        totals = by_frame.setdefault(key, [0, 0, 0])
        totals[0] += row["fn"] or 0
        totals[1] += row["fp"] or 0
        totals[2] += (row["tp"] or 0) + (row["n_detections"] or 0)
    keys = sorted(by_frame)
    chosen: list[tuple[int, int]] = []
    for measure in range(3):
        best = max(keys, key=lambda k: by_frame[k][measure], default=None)
        if best is not None and by_frame[best][measure] > 0 and best not in chosen:
            chosen.append(best)
    for index in np.linspace(0, len(keys) - 1, num=min(len(keys), SNAPSHOT_FRAMES)).astype(int):
        if len(chosen) >= SNAPSHOT_FRAMES:
            break
        if keys[index] not in chosen:
            chosen.append(keys[index])
    return sorted(chosen)


def _caption(row: Row) -> str:
    if row["status"] != "ok":
        return str(row["status"])
    if row["tp"] is None:
        return f"{row['n_detections']} found"
    return f"TP {row['tp']} FP {row['fp']} FN {row['fn']}"


def _frames_figure(out_dir: Path, stem: str, frames: pa.Table, methods: list[str]) -> str:
    mcap = out_dir / f"{stem}.mcap"
    chosen = _pick_frames(frames)
    if not chosen:
        return "_No frame to show._"
    if not mcap.is_file():
        return f"_No frame images: `{mcap.name}` is missing._"
    try:
        snapshots = read_snapshots(mcap, [s for _, s in chosen], methods)
    except PeopleposeError as err:
        log.warning("%s", err)
        return f"_No frame images: {err}._"
    if all(s.rgb is None for s in snapshots):
        return f"_No frame images: `{mcap.name}` has no rgb8/bgr8 image near these frames._"
    captions = {(r["stamp_ns"], r["method"]): _caption(r) for r in frames.to_pylist()}
    captions.update({(stamp, ""): f"frame {index}" for index, stamp in chosen})
    path = out_dir / "figures" / f"{stem}_frames.png"
    frames_figure(snapshots, methods, captions, path, f"{stem}: detections over the RGB image")
    return f"![{stem}: detections over the RGB image](figures/{path.name})"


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


def write_report(out_dir: Path) -> Path:
    """Write DIR/report.md and DIR/figures/*.png from DIR's tables and output MCAPs."""
    out_dir = Path(out_dir)
    summary = read_table(out_dir / "summary.parquet", "summary")
    frames = read_tables(out_dir, "frames")
    detections = read_tables(out_dir, "detections")
    truth = read_tables(out_dir, "truth")
    rows = summary.to_pylist()
    overall = sorted(
        (r for r in rows if r["recording"] == ALL), key=lambda r: method_key(r["method"])
    )
    recordings = sorted({r["recording"] for r in rows if r["recording"] != ALL})
    methods = [r["method"] for r in overall]
    failed = sorted({r["recording"] for r in rows if r["status"] == "failed"} - {ALL})
    gates = {r["gate_m"] for r in rows if r["gate_m"] is not None}
    gate_m = gates.pop() if len(gates) == 1 else DEFAULT_GATE_M
    sources = sorted({r["truth_source"] for r in overall if r["truth_source"]})
    total_frames = len(
        set(zip(frames["recording"].to_pylist(), frames["frame_index"].to_pylist(), strict=True))
    )
    lines = [
        "# peoplepose report",
        "",
        f"{len(recordings)} recording(s), {total_frames} frames, {len(methods)} detector(s); "
        f"matching gate {gate_m:g} m; truth from {', '.join(sources) or 'nowhere (no labels)'}.",
        "Accuracy = (TP + TN) / (TP + TN + FP + FN), hit rate = TP / (TP + FN), as in Ramey et "
        "al. (2017); a frame with no people and no detections is one TN; frames a detector could "
        "not run on are not counted.",
        "",
        f"Failed recordings: {', '.join(failed)}." if failed else "All recordings ran.",
        "",
        "## All recordings",
        "",
        markdown_table(paper_table(overall, paper=True)) if overall else "_No detector ran._",
        "",
    ]
    if overall:
        chart = accuracy_chart(
            methods,
            [r["accuracy"] for r in overall],
            [r["hit_rate"] for r in overall],
            out_dir / "figures" / "accuracy.png",
            "Accuracy and hit rate per detector, all recordings",
        )
        lines += [f"![Accuracy and hit rate per detector](figures/{chart.name})", ""]
        lines += ["## Detectors", ""]
        for row in overall:
            mine = [r for r in rows if r["method"] == row["method"] and r["recording"] != ALL]
            lines += [narrative(row["method"], row, mine), ""]
    lines += ["## Recordings", ""]
    for stem in recordings:
        mine = [r for r in rows if r["recording"] == stem]
        lines += [f"### {stem}", ""]
        bad = {(r["status"], r["error"]) for r in mine if r["status"] != "ok"}
        lines += [
            f"Status: **{s}**{'' if e is None else f' — {e}'}" for s, e in sorted(bad, key=str)
        ]
        lines += ["", markdown_table(paper_table(mine)), ""]
        rec_frames = _of(frames, "recording", stem)
        ran = sorted({r["method"] for r in mine if r["frames_run"] > 0}, key=method_key)
        if rec_frames.num_rows and ran:
            lines += [_frames_figure(out_dir, stem, rec_frames, ran), ""]
            lines += [
                _birdseye(
                    out_dir,
                    stem,
                    rec_frames,
                    _of(detections, "recording", stem),
                    _of(truth, "recording", stem),
                    ran,
                    gate_m,
                ),
                "",
            ]
    return _write_text(out_dir / "report.md", "\n".join(lines))


def _write_text(path: Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
