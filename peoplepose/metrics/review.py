"""Where to look: the frames of a recording where the detectors disagree most, ranked.

A frame scores one point per person of difference between fusion's count and the median count
of the other detectors, one per fusion track born or ended on it in mid-view (not on the
recording's first or last frame, its box clear of the border of the area where any box was
seen: the tables do not hold the image size), and the share of its detections that no other
detector confirms (see ``agreement``). The list keeps one frame per moment: each at least
``SPACING_FRAMES`` frames from a better-ranked one.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.metrics.tables import REVIEW_SCHEMA, Row, to_table, write_table

FUSION = "fusion"
REVIEW_FRAMES = 20
SPACING_FRAMES = 5
EDGE_FRACTION = 0.03


@dataclass
class _Frame:
    stamp_ns: int
    counts: dict[str, int]
    detections: int = 0
    unconfirmed: int = 0
    born: int = 0
    ended: int = 0


def _frames(frames: pa.Table) -> dict[int, _Frame]:
    found: dict[int, _Frame] = {}
    ran = frames.filter(frames["available"]).select(
        ["frame_index", "stamp_ns", "method", "n_detections"]
    )
    for row in ran.to_pylist():
        frame = found.setdefault(row["frame_index"], _Frame(row["stamp_ns"], {}))
        frame.counts[row["method"]] = row["n_detections"] or 0
    return found


def _track_events(tracks: pa.Table, first: int, last: int) -> tuple[list[int], list[int]]:
    """Frames where a track is born and where one ends, in mid-view."""
    if not tracks.num_rows:
        return [], []
    left = pc.min(tracks["bbox_x"]).as_py()
    right = pc.max(pc.add(tracks["bbox_x"], tracks["bbox_w"])).as_py()
    margin = EDGE_FRACTION * max(right - left, 1)
    spans: dict[str, list[tuple[int, int, int]]] = defaultdict(list)
    for row in tracks.select(["track_id", "frame_index", "bbox_x", "bbox_w"]).to_pylist():
        spans[row["track_id"]].append((row["frame_index"], row["bbox_x"], row["bbox_w"]))
    born: list[int] = []
    ended: list[int] = []
    for seen in spans.values():
        seen.sort()
        for (index, x, w), edge, events in ((seen[0], first, born), (seen[-1], last, ended)):
            inside = x - left > margin and right - (x + w) > margin
            if index != edge and inside:
                events.append(index)
    return born, ended


def _reasons(frame: _Frame, others: float | None) -> str:
    parts = []
    fusion = frame.counts.get(FUSION)
    if fusion is not None and others is not None and fusion != others:
        parts.append(f"fusion sees {fusion}, the others {others:g}")
    if frame.born:
        parts.append(f"{frame.born} track(s) born")
    if frame.ended:
        parts.append(f"{frame.ended} track(s) ended")
    if frame.unconfirmed:
        parts.append(f"{frame.unconfirmed} of {frame.detections} detections unconfirmed")
    return "; ".join(parts)


def review_table(
    recording: str,
    frames: pa.Table,
    detections: pa.Table,
    confirmed: npt.NDArray[np.bool_],
    limit: int = REVIEW_FRAMES,
    spacing: int = SPACING_FRAMES,
) -> pa.Table:
    """The ``limit`` frames of one recording with the highest disagreement score, ranked, each
    at least ``spacing`` frames from a better one (one frame per moment).

    ``frames`` and ``detections`` are the recording's tables; ``confirmed`` flags each
    detection row that another detector confirms. Frames that score 0 are left out.
    """
    by_frame = _frames(frames)
    if not by_frame:
        return REVIEW_SCHEMA.empty_table()
    indices = detections["frame_index"].to_numpy()
    for index, flag in zip(indices.tolist(), confirmed.tolist(), strict=True):
        if index in by_frame:
            by_frame[index].detections += 1
            by_frame[index].unconfirmed += not flag
    fused = detections.filter(
        pc.and_(pc.equal(detections["method"], FUSION), pc.is_valid(detections["track_id"]))
    )
    born, ended = _track_events(fused, min(by_frame), max(by_frame))
    for index in born:
        by_frame[index].born += 1
    for index in ended:
        by_frame[index].ended += 1
    scored: list[tuple[float, int, float | None]] = []
    for index, frame in by_frame.items():
        rest = [n for m, n in frame.counts.items() if m != FUSION]
        others = float(np.median(rest)) if rest else None
        fusion = frame.counts.get(FUSION)
        score = abs(fusion - others) if fusion is not None and others is not None else 0.0
        score += frame.born + frame.ended
        score += frame.unconfirmed / frame.detections if frame.detections else 0.0
        if score > 0:
            scored.append((score, index, others))
    scored.sort(key=lambda item: (-item[0], item[1]))
    chosen: list[tuple[float, int, float | None]] = []
    for item in scored:
        if len(chosen) < limit and all(abs(item[1] - c[1]) >= spacing for c in chosen):
            chosen.append(item)
    rows: list[Row] = []
    for rank, (score, index, others) in enumerate(chosen, start=1):
        frame = by_frame[index]
        rows.append(
            {
                "recording": recording,
                "rank": rank,
                "frame_index": index,
                "stamp_ns": frame.stamp_ns,
                "score": score,
                "reasons": _reasons(frame, others),
                "fusion_people": frame.counts.get(FUSION),
                "others_people": others,
                "detections": frame.detections,
                "unconfirmed": frame.unconfirmed,
                "tracks_born": frame.born,
                "tracks_ended": frame.ended,
            }
        )
    return to_table(rows, REVIEW_SCHEMA)


def write_reviews(
    out_dir: Path,
    stems: Iterable[str],
    frames: pa.Table,
    detections: pa.Table,
    confirmed: npt.NDArray[np.bool_],
) -> dict[str, Path]:
    """Write DIR/review/<stem>.parquet for each recording of ``stems``; returns their paths.
    Raises OutputError naming a table that cannot be written."""
    written = {}
    for stem in stems:
        mine = pc.equal(detections["recording"], stem).to_numpy(zero_copy_only=False)
        table = review_table(
            stem,
            frames.filter(pc.equal(frames["recording"], stem)),
            detections.filter(mine),
            confirmed[mine],
        )
        written[stem] = Path(out_dir) / "review" / f"{stem}.parquet"
        write_table(table, written[stem])
    return written
