"""How far detectors agree without truth: which detections another detector confirms.

A detection of method A is confirmed by method B on a frame when the gated Hungarian match of
A's and B's positions on that frame (the scoring's ``match``, at the run's gate) pairs it.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.metrics.matching import match
from peoplepose.metrics.tables.schemas import AGREEMENT_SCHEMA, ALL, Row, method_key, to_table

Pair = tuple[str, str, str]


@dataclass
class Confirmations:
    """Per detection row: whether another detector confirms it; and the counts per pair.

    ``confirmed`` is aligned with the detections table given to ``confirmations``;
    ``pairs[(recording, method, other)]`` = [A's detections on frames where B ran, of those
    the ones B confirms].
    """

    confirmed: npt.NDArray[np.bool_]
    pairs: dict[Pair, list[int]] = field(default_factory=dict)


def _ran(frames: pa.Table) -> dict[tuple[str, int], set[str]]:
    ran: dict[tuple[str, int], set[str]] = defaultdict(set)
    done = frames.filter(frames["available"]).select(["recording", "frame_index", "method"])
    for row in done.to_pylist():
        ran[(row["recording"], row["frame_index"])].add(row["method"])
    return ran


def confirmations(detections: pa.Table, frames: pa.Table, gate_m: float) -> Confirmations:
    """Which detections another detector confirms within ``gate_m``, frame by frame."""
    result = Confirmations(np.zeros(detections.num_rows, np.bool_))
    if not detections.num_rows:
        return result
    ran = _ran(frames)
    points = np.stack([detections[c].to_numpy() for c in ("x", "y", "z")], axis=1)
    recordings = detections["recording"].to_pylist()
    indices = detections["frame_index"].to_numpy()
    methods = detections["method"].to_pylist()
    by_frame: dict[tuple[str, int], dict[str, list[int]]] = defaultdict(lambda: defaultdict(list))
    for row, (recording, index, method) in enumerate(
        zip(recordings, indices.tolist(), methods, strict=True)
    ):
        by_frame[(recording, index)][method].append(row)
    for (recording, index), rows_of in by_frame.items():
        present = ran.get((recording, index), set()) | set(rows_of)
        for method in present:
            mine = np.asarray(rows_of.get(method, []), np.int64)
            for other in present - {method}:
                counts = result.pairs.setdefault((recording, method, other), [0, 0])
                counts[0] += len(mine)
                theirs = rows_of.get(other)
                if not len(mine) or not theirs:
                    continue
                paired = match(points[mine], points[theirs], gate_m).pairs[:, 0]
                counts[1] += len(paired)
                result.confirmed[mine[paired]] = True
    return result


def agreement_table(found: Confirmations) -> pa.Table:
    """The agreement table: per recording (and ``ALL``), method and other method, the share of
    the method's detections (on frames where the other ran) that the other confirms."""
    totals: dict[Pair, list[int]] = defaultdict(lambda: [0, 0])
    for (recording, method, other), (detections, confirmed) in found.pairs.items():
        for key in ((recording, method, other), (ALL, method, other)):
            totals[key][0] += detections
            totals[key][1] += confirmed
    rows: list[Row] = [
        {
            "recording": recording,
            "method": method,
            "other": other,
            "detections": detections,
            "confirmed": confirmed,
            "share": confirmed / detections if detections else None,
        }
        for (recording, method, other), (detections, confirmed) in sorted(
            totals.items(),
            key=lambda kv: (kv[0][0] == ALL, kv[0][0], method_key(kv[0][1]), method_key(kv[0][2])),
        )
    ]
    return to_table(rows, AGREEMENT_SCHEMA)


@dataclass
class PeopleStats:
    """One method's detections over some frames: how many, how sure, how many confirmed, and
    (from the frames table) on how many frames it saw anyone and the most it saw on one."""

    people: int = 0
    confidence_sum: float = 0.0
    confirmed: int = 0
    frames_with_people: int = 0
    people_max: int | None = None

    def merge(self, other: PeopleStats) -> None:
        """Add another set of stats to these."""
        self.people += other.people
        self.confidence_sum += other.confidence_sum
        self.confirmed += other.confirmed
        self.frames_with_people += other.frames_with_people
        if other.people_max is not None:
            self.people_max = max(self.people_max or 0, other.people_max)


def people_stats(detections: pa.Table, found: Confirmations) -> dict[tuple[str, str], PeopleStats]:
    """Per (recording, method): detections, their summed confidence, the confirmed ones."""
    stats: dict[tuple[str, str], PeopleStats] = defaultdict(PeopleStats)
    work = pa.table(
        {
            "recording": detections["recording"],
            "method": detections["method"],
            "confidence": pc.cast(detections["confidence"], pa.float64()),
            "confirmed": pa.array(found.confirmed.astype(np.int64)),
        }
    )
    grouped = work.group_by(["recording", "method"]).aggregate(
        [("confidence", "count"), ("confidence", "sum"), ("confirmed", "sum")]
    )
    for row in grouped.to_pylist():
        stats[(row["recording"], row["method"])] = PeopleStats(
            people=row["confidence_count"],
            confidence_sum=row["confidence_sum"] or 0.0,
            confirmed=row["confirmed_sum"] or 0,
        )
    return dict(stats)
