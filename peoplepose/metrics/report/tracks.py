"""Figures of one recording over time: people per frame per detector, and fusion's tracks."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib
import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc
from matplotlib.figure import Figure

from peoplepose.methods import colour
from peoplepose.metrics.report.figures import save_figure

Track = tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]


def track_paths(detections: pa.Table, method: str = "fusion") -> dict[str, Track]:
    """Each track of ``method``: its frame indices and (x, z) positions, in frame order."""
    mine = detections.filter(
        pc.and_(pc.equal(detections["method"], method), pc.is_valid(detections["track_id"]))
    )
    rows: dict[str, list[tuple[int, float, float]]] = defaultdict(list)
    for row in mine.select(["track_id", "frame_index", "x", "z"]).to_pylist():
        rows[row["track_id"]].append((row["frame_index"], row["x"], row["z"]))
    paths = {}
    for track, seen in rows.items():
        seen.sort()
        paths[track] = (
            np.array([s[0] for s in seen], np.int64),
            np.array([(s[1], s[2]) for s in seen], np.float64).reshape(-1, 2),
        )
    return dict(sorted(paths.items(), key=lambda kv: int(kv[1][0][0])))


def timeline_figure(
    counts: Mapping[str, tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]],
    tracks: Mapping[str, Track],
    path: Path,
    title: str,
) -> Path:
    """People per frame for each method (frame indices, counts) and, below, each track's
    lifetime as a bar from its first to its last frame."""
    rows = 2 if tracks else 1
    height = 2.6 + (0.8 + 0.18 * min(len(tracks), 40) if tracks else 0.0)
    figure = Figure(figsize=(8.0, height), layout="constrained")
    figure.suptitle(title, fontsize=10)
    grid = figure.subplots(rows, 1, squeeze=False, sharex=True)
    axes = grid[0][0]
    for method, (indices, values) in counts.items():
        axes.step(indices, values, where="mid", color=colour(method), label=method, linewidth=1.4)
    axes.set_ylabel("people in frame", fontsize=8)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, ncols=min(6, max(1, len(counts))), loc="upper left")
    if tracks:
        bars = grid[1][0]
        for row, (track, (indices, _)) in enumerate(tracks.items()):
            start, end = int(indices[0]), int(indices[-1])
            bars.broken_barh([(start - 0.4, end - start + 0.8)], (row - 0.35, 0.7), color="#d62728")
            bars.text(end + 0.6, row, track, va="center", fontsize=6)
        bars.set_ylim(len(tracks) - 0.5, -0.5)
        bars.set_yticks([])
        bars.set_ylabel(f"fusion tracks ({len(tracks)})", fontsize=8)
        bars.grid(axis="x", alpha=0.3)
    grid[-1][0].set_xlabel("frame", fontsize=8)
    return save_figure(figure, path)


def tracks_birdseye_figure(
    tracks: Mapping[str, Track],
    others: Mapping[str, npt.NDArray[np.float64]],
    path: Path,
    title: str,
) -> Path:
    """Top view (x right, z forward): each track's path in its own colour, and the other
    methods' detections (x, z) as faint dots."""
    figure = Figure(figsize=(6.0, 5.2), layout="constrained")
    figure.suptitle(title, fontsize=10)
    axes = figure.add_subplot()
    every: Sequence[npt.NDArray[np.float64]] = [
        *(p for _, p in tracks.values()),
        *others.values(),
    ]
    stacked = np.concatenate([np.zeros((1, 2)), *(p.reshape(-1, 2) for p in every)])
    finite = stacked[np.isfinite(stacked).all(axis=1)]
    for method, points in others.items():
        if not len(points):
            continue
        tone = colour(method)
        axes.scatter(points[:, 0], points[:, 1], s=6, alpha=0.25, color=tone, label=method)
    palette = [matplotlib.colormaps["tab20b"](i / 19) for i in range(20)]
    for number, (track, (_, points)) in enumerate(tracks.items()):
        shade = palette[number % len(palette)]
        axes.plot(points[:, 0], points[:, 1], "-o", color=shade, markersize=2.5, linewidth=1.2)
        axes.annotate(track, points[-1], fontsize=6, color=shade)
    axes.scatter([0], [0], marker="^", s=60, color="grey", label="camera")
    reach_x = max(2.0, float(np.abs(finite[:, 0]).max()) + 0.5)
    axes.set_xlim(-reach_x, reach_x)
    axes.set_ylim(-0.2, max(4.0, float(finite[:, 1].max()) + 0.5))
    axes.set_aspect("equal", adjustable="box")
    axes.set_xlabel("x (m, right)", fontsize=8)
    axes.set_ylabel("z (m, forward)", fontsize=8)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, loc="upper left")
    axes.set_title(f"{len(tracks)} fusion track(s)", fontsize=9)
    return save_figure(figure, path)
