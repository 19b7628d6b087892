"""True people positions of a frame: from a synthetic recording's ground truth or its labels."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from peoplepose.frame import Frame

TruthSource = Literal["ground_truth", "labels"]


@dataclass(frozen=True)
class Truth:
    """The people really in a frame: positions (N, 3) metres, ids (N,), and where they came from."""

    positions: npt.NDArray[np.float64]
    ids: npt.NDArray[np.int64]
    source: TruthSource


def truth_from_labels(
    labels: npt.NDArray[np.integer], points: npt.NDArray[np.floating], min_pixels: int = 20
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """One person per label id with >= ``min_pixels`` valid-depth pixels, at their median point."""
    if labels.shape != points.shape[:2] or points.ndim != 3 or points.shape[2] != 3:
        msg = f"labels (H, W) and points (H, W, 3) must agree, got {labels.shape}, {points.shape}"
        raise ValueError(msg)
    valid = (labels > 0) & np.isfinite(points).all(axis=2)
    ids = labels[valid].astype(np.int64)
    xyz = points[valid].astype(np.float64)
    order = np.argsort(ids, kind="stable")
    ids, xyz = ids[order], xyz[order]
    unique, starts, counts = np.unique(ids, return_index=True, return_counts=True)
    keep = counts >= min_pixels
    positions = [
        np.median(xyz[s : s + c], axis=0) for s, c in zip(starts[keep], counts[keep], strict=True)
    ]
    stacked = np.array(positions, dtype=np.float64).reshape(-1, 3)
    return stacked, unique[keep].astype(np.int64)


def _ground_truth_ids(frame: Frame) -> npt.NDArray[np.int64]:
    """Each true person's id: its first non-empty ``id``, ``person_id`` (what synth writes) or
    ``track_id`` attribute, else its place in the list (from 1)."""
    assert frame.ground_truth is not None
    ids = []
    for index, person in enumerate(frame.ground_truth.poses):
        get = person.attributes.get
        raw = get("id") or get("person_id") or get("track_id") or ""
        ids.append(int(raw) if raw.lstrip("-").isdigit() else index + 1)
    return np.array(ids, dtype=np.int64)


def frame_truth(frame: Frame, min_pixels: int = 20) -> Truth | None:
    """The frame's true people: its ground truth if it has one, else its labels, else None."""
    if frame.ground_truth is not None:
        return Truth(frame.ground_truth.positions(), _ground_truth_ids(frame), "ground_truth")
    if frame.labels is None or frame.depth is None:
        return None
    positions, ids = truth_from_labels(frame.labels, frame.points(), min_pixels)
    return Truth(positions, ids, "labels")
