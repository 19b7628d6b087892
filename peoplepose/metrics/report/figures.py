"""The report's figures, drawn with matplotlib's object API (Agg canvas, no pyplot state)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from peoplepose.atomicfile import atomic_path
from peoplepose.methods import colour
from peoplepose.metrics.report.snapshots import Snapshot
from peoplepose.people import PeoplePoseList

PAPER_ACCURACY = {"multimask": 90.8, "tabletop": 40.0, "face": 22.2, "ppm": 15.7, "hog": 8.9}
MASK_ALPHA = 0.45


def save_figure(figure: Figure, path: Path, dpi: int = 110) -> Path:
    """Write ``figure`` to ``path`` (format from its suffix) atomically; raises OutputError
    naming ``path`` when it cannot be written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or None)
    return path


def accuracy_chart(
    methods: Sequence[str],
    accuracy: Sequence[float | None],
    hit_rate: Sequence[float | None],
    path: Path,
    title: str,
) -> Path:
    """Accuracy and hit rate (%) per detector, as the paper's Figure 11, with its accuracies."""
    figure = Figure(figsize=(max(5.0, 1.2 * len(methods) + 2.0), 3.8), layout="constrained")
    axes = figure.add_subplot()
    where = np.arange(len(methods))
    width = 0.38
    for shift, values, hatch in ((-width / 2, accuracy, ""), (width / 2, hit_rate, "//")):
        heights = [np.nan if v is None else 100.0 * v for v in values]
        bars = axes.bar(
            where + shift,
            np.nan_to_num(heights),
            width,
            color=[colour(m) for m in methods],
            alpha=1.0 if not hatch else 0.55,
            hatch=hatch,
            edgecolor="black",
            linewidth=0.6,
        )
        texts = ["n/a" if np.isnan(h) else f"{h:.0f}" for h in heights]
        axes.bar_label(bars, texts, fontsize=8, padding=2)
    paper = [(i, PAPER_ACCURACY[m]) for i, m in enumerate(methods) if m in PAPER_ACCURACY]
    if paper:
        xs, ys = zip(*paper, strict=True)
        axes.scatter(
            np.array(xs) - width / 2,
            ys,
            marker="_",
            s=500,
            color="black",
            linewidths=2,
            zorder=3,
        )
    axes.set_xticks(where, list(methods))
    axes.set_ylim(0, 112)
    axes.set_ylabel("%")
    axes.set_title(title)
    handles: list[Artist] = [
        Patch(facecolor="#bbbbbb", edgecolor="black", label="accuracy"),
        Patch(facecolor="#dddddd", edgecolor="black", hatch="//", label="hit rate"),
    ]
    if paper:
        handles.append(Line2D([], [], color="black", linewidth=2, label="paper's accuracy"))
    axes.legend(handles=handles, loc="upper right", fontsize=8, ncols=3, frameon=False)
    axes.grid(axis="y", alpha=0.3)
    return save_figure(figure, path)


def tint(
    rgb: npt.NDArray[np.uint8], people: PeoplePoseList, hex_colour: str
) -> npt.NDArray[np.uint8]:
    """The image with every person's mask tinted in one colour."""
    out = rgb.astype(np.float32)
    tone = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)], np.float32)
    height, width = rgb.shape[:2]
    for person in people.poses:
        if person.user is None:
            continue
        x0, y0 = person.offset_x, person.offset_y
        x1, y1 = min(x0 + person.user.shape[1], width), min(y0 + person.user.shape[0], height)
        cx0, cy0 = max(x0, 0), max(y0, 0)
        if cx0 >= x1 or cy0 >= y1:
            continue
        mask = person.user[cy0 - y0 : y1 - y0, cx0 - x0 : x1 - x0] > 0
        region = out[cy0:y1, cx0:x1]
        region[mask] = (1 - MASK_ALPHA) * region[mask] + MASK_ALPHA * tone
    return out.astype(np.uint8)


def _draw_people(axes: Axes, people: PeoplePoseList, hex_colour: str) -> None:
    for person in people.poses:
        x, y, w, h = person.bbox
        if w == 0 or h == 0:
            continue
        axes.add_patch(Rectangle((x, y), w, h, fill=False, edgecolor=hex_colour, linewidth=1.8))
        axes.text(
            x + 2,
            y + 2,
            f"{person.confidence:.2f}  z={person.position[2]:.1f} m",
            color="white",
            fontsize=7,
            va="top",
            bbox={"facecolor": hex_colour, "alpha": 0.8, "pad": 1, "edgecolor": "none"},
        )


def frames_figure(
    snapshots: Sequence[Snapshot],
    methods: Sequence[str],
    captions: Mapping[tuple[int, str], str],
    path: Path,
    title: str,
) -> Path:
    """A grid: one row per frame, one column per method, its people over the RGB image."""
    rows, cols = len(snapshots), len(methods)
    figure = Figure(figsize=(max(2.9 * cols + 0.4, 6.5), 2.45 * rows + 0.5), layout="constrained")
    figure.suptitle(title, fontsize=10)
    grid = figure.subplots(rows, cols, squeeze=False)
    shapes = [s.rgb.shape[:2] for s in snapshots if s.rgb is not None]
    height, width = shapes[0] if shapes else (480, 640)
    for r, snapshot in enumerate(snapshots):
        for c, method in enumerate(methods):
            axes = grid[r][c]
            people = snapshot.people.get(method, PeoplePoseList(method))
            if snapshot.rgb is not None:
                shown = tint(snapshot.rgb, people, colour(method))[::2, ::2]
                axes.imshow(shown, extent=(0, width, height, 0), interpolation="bilinear")
            else:
                axes.set_facecolor("#dddddd")
                axes.text(
                    width / 2,
                    height / 2,
                    "no colour image",
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="#555555",
                )
            axes.set_xlim(0, width)
            axes.set_ylim(height, 0)
            axes.set_aspect("equal")
            _draw_people(axes, people, colour(method))
            axes.set_xticks([])
            axes.set_yticks([])
            caption = captions.get((snapshot.stamp_ns, method), "")
            axes.set_title(f"{method}: {caption}", fontsize=8, color=colour(method))
            if c == 0:
                axes.set_ylabel(captions.get((snapshot.stamp_ns, ""), ""), fontsize=8)
    return save_figure(figure, path, dpi=85)


def birdseye_figure(
    truth: npt.NDArray[np.float64],
    detections: Mapping[str, tuple[npt.NDArray[np.float64], npt.NDArray[np.int8]]],
    path: Path,
    title: str,
) -> Path:
    """Top view (x right, z forward) per method: truth, and detections paired or not.

    Each detection's state is 1 (paired), 0 (unpaired, FP) or -1 (on a frame without truth).
    Without truth (an empty ``truth``) the detections are drawn in the method's colour.
    """
    methods = list(detections)
    cols = max(1, min(3, len(methods)))
    rows = max(1, -(-len(methods) // cols))
    figure = Figure(figsize=(3.4 * cols, 3.3 * rows + 0.4), layout="constrained")
    figure.suptitle(title, fontsize=10)
    grid = figure.subplots(rows, cols, squeeze=False, sharex=True, sharey=True)
    every = np.concatenate([truth.reshape(-1, 3), *(p for p, _ in detections.values())])
    finite = every[np.isfinite(every).all(axis=1)]
    reach_x = max(2.0, float(np.abs(finite[:, 0]).max(initial=0.0)) + 0.5)
    reach_z = max(4.0, float(finite[:, 2].max(initial=0.0)) + 0.5)
    for index, axes in enumerate(grid.flat):
        if index >= len(methods):
            axes.set_visible(False)
            continue
        method = methods[index]
        points, state = detections[method]
        if len(truth):
            axes.scatter(truth[:, 0], truth[:, 2], marker="x", s=30, color="black", label="truth")
            for value, tone, label in (
                (1, "#2ca02c", "paired"),
                (0, "#d62728", "FP"),
                (-1, "#aaaaaa", "frame not scored"),
            ):
                keep = state == value
                axes.scatter(
                    points[keep, 0], points[keep, 2], s=12, color=tone, alpha=0.6, label=label
                )
            caption = f"{method} ({int((state == 1).sum())} paired, {int((state == 0).sum())} FP)"
        else:
            axes.scatter(
                points[:, 0],
                points[:, 2],
                s=12,
                color=colour(method),
                alpha=0.6,
                label="detections (no truth)",
            )
            caption = f"{method} ({len(points)} detections)"
        axes.scatter([0], [0], marker="^", s=60, color="grey", label="camera")
        axes.set_xlim(-reach_x, reach_x)
        axes.set_ylim(-0.2, reach_z)
        axes.set_aspect("equal", adjustable="box")
        axes.set_title(caption, fontsize=9, color=colour(method))
        axes.grid(alpha=0.3)
        axes.set_xlabel("x (m, right)", fontsize=8)
        axes.set_ylabel("z (m, forward)", fontsize=8)
        if index == 0:
            axes.legend(fontsize=7, loc="upper left")
    return save_figure(figure, path)
