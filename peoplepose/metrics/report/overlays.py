"""Overlays: each method's people drawn over RGB frames read back from the output MCAP."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from peoplepose.errors import PeopleposeError
from peoplepose.metrics.report.figures import frames_figure
from peoplepose.metrics.report.snapshots import read_snapshots

log = logging.getLogger(__name__)
Row = dict[str, Any]
SNAPSHOT_FRAMES = 3


def pick_frames(frames: pa.Table) -> list[tuple[int, int]]:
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


def frames_overlay(
    out_dir: Path,
    stem: str,
    frames: pa.Table,
    methods: list[str],
    chosen: list[tuple[int, int]] | None = None,
    name: str = "frames",
    title: str = "detections over the RGB image",
) -> str:
    """Markdown for DIR/figures/<stem>_<name>.png: every method's people over the RGB image of
    the ``chosen`` (frame index, stamp) frames, by default a few telling ones."""
    mcap = out_dir / f"{stem}.mcap"
    chosen = pick_frames(frames) if chosen is None else chosen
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
    path = out_dir / "figures" / f"{stem}_{name}.png"
    frames_figure(snapshots, methods, captions, path, f"{stem}: {title}")
    return f"![{stem}: {title}](figures/{path.name})"
