"""Report sections: the run's status, the recordings without labels, tracks, where to look."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.metrics.report.overlays import frames_overlay
from peoplepose.metrics.report.text import markdown_table
from peoplepose.metrics.report.tracks import (
    timeline_figure,
    track_paths,
    tracks_birdseye_figure,
)
from peoplepose.metrics.report.unlabelled import agreement_table, people_rows, people_table
from peoplepose.metrics.tables import ALL, method_key

Row = dict[str, Any]
MANIFEST = "manifest.json"
REVIEW_LINES = 5
REVIEW_OVERLAYS = 3


def _manifest_failures(out_dir: Path) -> dict[str, str]:
    """Recordings DIR/manifest.json records as failed (or never finished), with the reason."""
    try:
        data = json.loads((out_dir / MANIFEST).read_text())
    except (OSError, ValueError):
        return {}
    found = {}
    for stem, entry in dict(data.get("recordings", {})).items():
        if entry.get("status") != "ok":
            found[stem] = entry.get("error") or f"status {entry.get('status')}"
    return found


def status_lines(out_dir: Path, rows: Sequence[Row]) -> list[str]:
    """The run's status, failures first: which recordings failed and why, which partly failed;
    "All recordings ran." only when every recording of the summary and manifest is ok."""
    failed = _manifest_failures(out_dir)
    failed.update({r["recording"]: r["error"] or "failed" for r in rows if r["status"] == "failed"})
    failed.pop(ALL, None)
    partial = sorted({(r["recording"], r["error"] or "") for r in rows if r["status"] == "partial"})
    partial = [(stem, error) for stem, error in partial if stem != ALL and stem not in failed]
    known = {r["recording"] for r in rows} - {ALL} | set(failed)
    if not known:
        return ["**No recording ran.**"]
    if not failed and not partial:
        return ["All recordings ran."]
    lines = []
    if failed:
        lines.append(f"**{len(failed)} of {len(known)} recording(s) failed:**")
        lines += [f"- `{stem}`: {error}" for stem, error in sorted(failed.items())]
    if partial:
        lines.append(f"**{len({s for s, _ in partial})} recording(s) partly failed:**")
        lines += [f"- `{stem}`: {error}" for stem, error in partial]
    return lines


def people_section(rows: Sequence[Row], agreement: pa.Table, recordings: list[str]) -> list[str]:
    """The people counts of ``recordings`` and the detector-by-detector agreement table."""
    lines = [markdown_table(people_table(people_rows(rows, recordings))), ""]
    if agreement.num_rows:
        lines += [
            "Agreement: the share (%) of the row detector's detections that the column detector "
            "confirms within the gate, on frames where both ran.",
            "",
            markdown_table(agreement_table(agreement, recordings)),
            "",
        ]
    return lines


def _per_frame(frames: pa.Table, methods: list[str]) -> dict[str, tuple[Any, Any]]:
    counts = {}
    ran = frames.filter(frames["available"])
    for method in methods:
        mine = ran.filter(pc.equal(ran["method"], method)).sort_by("frame_index")
        counts[method] = (
            mine["frame_index"].to_numpy(),
            mine["n_detections"].fill_null(0).to_numpy(),
        )
    return counts


def tracks_section(
    out_dir: Path, stem: str, frames: pa.Table, detections: pa.Table, methods: list[str]
) -> list[str]:
    """People per frame over time (with fusion's tracks) and a top view of the tracks."""
    tracks = track_paths(detections)
    folder = out_dir / "figures"
    timeline = timeline_figure(
        _per_frame(frames, methods),
        tracks,
        folder / f"{stem}_timeline.png",
        f"{stem}: people per frame" + (" and fusion's tracks" if tracks else ""),
    )
    lines = [f"![{stem}: people per frame over time](figures/{timeline.name})", ""]
    if tracks:
        others = {}
        for method in methods:
            if method == "fusion":
                continue
            mine = detections.filter(pc.equal(detections["method"], method))
            others[method] = np.stack([mine["x"].to_numpy(), mine["z"].to_numpy()], axis=1)
        top = tracks_birdseye_figure(
            tracks, others, folder / f"{stem}_tracks.png", f"{stem}: top view of the tracks"
        )
        lines += [f"![{stem}: top view of fusion's tracks](figures/{top.name})", ""]
    return lines


def review_section(
    out_dir: Path, stem: str, review: pa.Table, frames: pa.Table, methods: list[str]
) -> list[str]:
    """The first frames of DIR/review/<stem>.parquet, and the first few as overlays."""
    if not review.num_rows:
        return ["_Where to look: the detectors agree on every frame._", ""]
    first = sorted(review.to_pylist(), key=lambda r: r["rank"])
    lines = [
        f"**Where to look** (first {min(REVIEW_LINES, len(first))} of {len(first)} in "
        f"`review/{stem}.parquet`):",
        "",
        markdown_table(
            [["rank", "frame", "score", "why"]]
            + [
                [str(r["rank"]), str(r["frame_index"]), f"{r['score']:.2f}", r["reasons"]]
                for r in first[:REVIEW_LINES]
            ]
        ),
        "",
    ]
    chosen = sorted((r["frame_index"], r["stamp_ns"]) for r in first[:REVIEW_OVERLAYS])
    lines += [frames_overlay(out_dir, stem, frames, methods, chosen, "review", "where to look"), ""]
    return lines


def methods_of(rows: Sequence[Row]) -> list[str]:
    """The methods that ran on some frame of ``rows``, in the paper's order."""
    return sorted({r["method"] for r in rows if r["frames_run"] > 0}, key=method_key)


FLOOR_KINDS = ("tf", "fitted", "carried", "none")


def floor_section(frames: pa.Table, methods: list[str]) -> list[str]:
    """Per detector that uses a floor, how many frames got it from tf, fitted, carried or not
    at all."""
    if "floor" not in frames.column_names:
        return []
    counts: dict[str, dict[str, int]] = {}
    for method, floor in zip(
        frames["method"].to_pylist(), frames["floor"].to_pylist(), strict=True
    ):
        if floor is not None:
            per_kind = counts.setdefault(method, dict.fromkeys(FLOOR_KINDS, 0))
            per_kind[floor] = per_kind.get(floor, 0) + 1
    used = [m for m in methods if m in counts]
    if not used:
        return []
    seen = {kind for per_kind in counts.values() for kind, n in per_kind.items() if n}
    kinds = [*FLOOR_KINDS, *sorted(seen - set(FLOOR_KINDS))]
    table = [["floor (frames)", *used]]
    table += [[kind, *(str(counts[m].get(kind, 0)) for m in used)] for kind in kinds]
    return ["How each detector got the floor:", "", markdown_table(table), ""]
