"""Tracking scores of a run's tables: CLEAR-MOT per recording and method with tracks."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import fields

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.metrics.tracking import TrackFrame, TrackingScores, clear_mot

Positions = list[tuple[float, float, float]]


def combine_scores(scores: Sequence[TrackingScores]) -> TrackingScores:
    """Scores of several sequences as one: their counts added."""
    totals = {f.name: sum(getattr(s, f.name) for s in scores) for f in fields(TrackingScores)}
    return TrackingScores(**totals)


def _by_frame(table: pa.Table, id_column: str) -> dict[int, tuple[list[int], Positions]]:
    grouped: dict[int, tuple[list[int], Positions]] = defaultdict(lambda: ([], []))
    for row in table.select(["frame_index", id_column, "x", "y", "z"]).to_pylist():
        ids, positions = grouped[row["frame_index"]]
        ids.append(int(row[id_column]))
        positions.append((row["x"], row["y"], row["z"]))
    return grouped


def _array(ids: list[int]) -> npt.NDArray[np.int64]:
    return np.asarray(ids, np.int64)


def _sequence(
    frame_indices: Sequence[int],
    truth: dict[int, tuple[list[int], Positions]],
    tracks: dict[int, tuple[list[int], Positions]],
) -> Iterator[TrackFrame]:
    for index in frame_indices:
        truth_ids, truth_pos = truth.get(index, ([], []))
        track_ids, track_pos = tracks.get(index, ([], []))
        yield _array(truth_ids), truth_pos, _array(track_ids), track_pos


def _tracked(detections: pa.Table) -> pa.Table:
    """The detections that carry a ``track_id``."""
    return detections.filter(pc.is_valid(detections["track_id"]))


def tracked_recordings(detections: pa.Table) -> set[str]:
    """The recordings some of whose detections carry a ``track_id``."""
    return set(pc.unique(_tracked(detections)["recording"]).to_pylist())


def tracking_scores(
    frames: pa.Table, detections: pa.Table, truth: pa.Table, gate_m: float
) -> dict[tuple[str, str], TrackingScores]:
    """CLEAR-MOT for every (recording, method) whose detections carry a ``track_id``.

    The sequence is the method's scored frames (it ran and the frame had truth), in order.
    """
    tracked = _tracked(detections)
    scores: dict[tuple[str, str], TrackingScores] = {}
    pairs = {
        (r["recording"], r["method"]) for r in tracked.select(["recording", "method"]).to_pylist()
    }
    for recording, method in sorted(pairs):
        mine = frames.filter(
            pc.and_(pc.equal(frames["recording"], recording), pc.equal(frames["method"], method))
        )
        scored = mine.filter(pc.and_(mine["available"], pc.is_valid(mine["tp"])))
        indices = sorted(scored["frame_index"].to_pylist())
        own = tracked.filter(
            pc.and_(pc.equal(tracked["recording"], recording), pc.equal(tracked["method"], method))
        )
        own = own.append_column("track", pc.cast(own["track_id"], pa.int64()))
        rec_truth = truth.filter(pc.equal(truth["recording"], recording))
        scores[(recording, method)] = clear_mot(
            _sequence(indices, _by_frame(rec_truth, "truth_id"), _by_frame(own, "track")), gate_m
        )
    return scores
