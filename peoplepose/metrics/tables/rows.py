"""Table rows built from one frame's results: detections, truth people, one frame row."""

from __future__ import annotations

import json

from peoplepose.metrics.counts import FrameScore
from peoplepose.metrics.scoring import FrameMatch
from peoplepose.metrics.tables.schemas import Row
from peoplepose.metrics.truth import Truth
from peoplepose.people import PeoplePoseList


def detection_rows(
    recording: str, frame_index: int, stamp_ns: int, people: PeoplePoseList
) -> list[Row]:
    """One row per person a method found in one frame."""
    rows = []
    for index, person in enumerate(people.poses):
        bbox_x, bbox_y, bbox_w, bbox_h = person.bbox
        x, y, z = person.position
        rows.append(
            {
                "recording": recording,
                "frame_index": frame_index,
                "stamp_ns": stamp_ns,
                "method": people.method,
                "person_index": index,
                "x": x,
                "y": y,
                "z": z,
                "confidence": person.confidence,
                "bbox_x": bbox_x,
                "bbox_y": bbox_y,
                "bbox_w": bbox_w,
                "bbox_h": bbox_h,
                "mask_pixels": person.mask_pixels,
                "std_dev": person.std_dev,
                "track_id": person.attributes.get("track_id"),
                "person_name": person.person_name,
                "attributes": json.dumps(person.attributes, sort_keys=True),
            }
        )
    return rows


def truth_rows(recording: str, frame_index: int, stamp_ns: int, truth: Truth) -> list[Row]:
    """One row per true person of one frame."""
    return [
        {
            "recording": recording,
            "frame_index": frame_index,
            "stamp_ns": stamp_ns,
            "truth_id": person_id,
            "x": x,
            "y": y,
            "z": z,
            "source": truth.source,
        }
        for (x, y, z), person_id in zip(truth.positions.tolist(), truth.ids.tolist(), strict=True)
    ]


def frame_row(
    recording: str,
    frame_index: int,
    stamp_ns: int,
    method: str,
    people: PeoplePoseList | None,
    score: FrameScore | None,
    runtime_ms: float,
    truth_source: str | None,
    error: str | None = None,
    n_truth: int | None = None,
) -> Row:
    """One row for one method on one frame.

    ``people`` None (or not available) means the method could not run: its counts are null and
    the frame is no negative. ``score`` None means the frame has no truth. ``error`` is the
    message of a detector exception on this frame. ``n_truth`` defaults to TP + FN. ``floor``
    is how the method got the frame's floor (``people.floor``: tf, fitted, carried, none;
    null: no floor used).
    """
    available = error is None and people is not None and people.available
    scored = score if available else None
    if n_truth is None and score is not None:
        n_truth = score.tp + score.fn
    status = "error" if error is not None else "ok" if available else "unavailable"
    return {
        "recording": recording,
        "frame_index": frame_index,
        "stamp_ns": stamp_ns,
        "method": method,
        "n_detections": len(people) if available and people is not None else None,
        "n_truth": n_truth,
        "tp": None if scored is None else scored.tp,
        "fp": None if scored is None else scored.fp,
        "fn": None if scored is None else scored.fn,
        "tn": None if scored is None else scored.tn,
        "runtime_ms": float(runtime_ms),
        "available": available,
        "truth_source": truth_source,
        "error_sum_m": None if scored is None else scored.error_sum,
        "status": status,
        "error": error,
        "floor": None if people is None else people.floor,
    }


def match_rows(
    recording: str,
    frame_index: int,
    stamp_ns: int,
    people: PeoplePoseList,
    truth: Truth,
    scored: FrameMatch,
) -> list[Row]:
    """One row per detection (TP with its truth person, or FP) and per missed person (FN)."""
    key = {"recording": recording, "frame_index": frame_index, "stamp_ns": stamp_ns}
    paired = {
        int(d): (int(t), float(m))
        for (t, d), m in zip(
            scored.match.pairs.tolist(), scored.match.distances.tolist(), strict=True
        )
    }
    rows = []
    for index, person in enumerate(people.poses):
        x, y, z = person.position
        row: Row = {**key, "method": people.method, "person_index": index}
        row.update(confidence=person.confidence, x=x, y=y, z=z)
        if index in paired:
            truth_index, distance = paired[index]
            tx, ty, tz = truth.positions[truth_index].tolist()
            row.update(outcome="TP", truth_id=int(truth.ids[truth_index]), distance_m=distance)
            row.update(truth_x=tx, truth_y=ty, truth_z=tz)
        else:
            row.update(outcome="FP", truth_id=None, distance_m=None)
            row.update(truth_x=None, truth_y=None, truth_z=None)
        rows.append(row)
    for truth_index in scored.match.unmatched_truth.tolist():
        tx, ty, tz = truth.positions[truth_index].tolist()
        rows.append(
            {
                **key,
                "method": people.method,
                "outcome": "FN",
                "person_index": None,
                "truth_id": int(truth.ids[truth_index]),
                "distance_m": None,
                "confidence": None,
                "x": None,
                "y": None,
                "z": None,
                "truth_x": tx,
                "truth_y": ty,
                "truth_z": tz,
            }
        )
    return rows
