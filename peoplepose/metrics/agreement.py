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

from peoplepose.assignment import match
from peoplepose.metrics.counts import PeopleStats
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


def _frame_keys(table: pa.Table, codes: dict[str, int]) -> npt.NDArray[np.int64]:
    """One integer per (recording, frame_index) of each row."""
    recording = np.array([codes[r] for r in table["recording"].to_pylist()], np.int64)
    return np.asarray(
        (recording << 32) + table["frame_index"].to_numpy().astype(np.int64), np.int64
    )


def _by_frame(
    keys: npt.NDArray[np.int64], rows: npt.NDArray[np.int64]
) -> list[npt.NDArray[np.int64]]:
    """``rows`` split into groups of one frame key."""
    order = np.argsort(keys[rows], kind="stable")
    sorted_rows = rows[order]
    _, starts = np.unique(keys[sorted_rows], return_index=True)
    return [np.asarray(group, np.int64) for group in np.split(sorted_rows, starts[1:])]


def _gated_pairs(
    points: npt.NDArray[np.float64],
    keys: npt.NDArray[np.int64],
    a: npt.NDArray[np.int64],
    b: npt.NDArray[np.int64],
    gate_m: float,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Rows of ``a`` and ``b`` that ``match`` pairs, frame by frame.

    Where no detection of a frame has two candidates within the gate, those candidates are the
    pairs (the assignment takes every gated pair it can); ``match`` runs on the other frames.
    """
    order = np.argsort(keys[b], kind="stable")
    sorted_keys = keys[b][order]
    lo = np.searchsorted(sorted_keys, keys[a], "left")
    counts = np.searchsorted(sorted_keys, keys[a], "right") - lo
    left = np.repeat(np.arange(len(a)), counts)
    within = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    right = order[np.repeat(lo, counts) + within]
    distance = np.linalg.norm(points[a[left]] - points[b[right]], axis=1)
    keep = distance <= gate_m
    left, right = left[keep], right[keep]
    many_a = np.bincount(left, minlength=len(a)) > 1
    many_b = np.bincount(right, minlength=len(b)) > 1
    choice = np.unique(np.concatenate([keys[a][many_a], keys[b][many_b]]))
    simple = ~np.isin(keys[a][left], choice)
    found_a, found_b = [a[left[simple]]], [b[right[simple]]]
    if len(choice):
        groups_a = _by_frame(keys, a[np.isin(keys[a], choice)])
        groups_b = _by_frame(keys, b[np.isin(keys[b], choice)])
        for rows_a, rows_b in zip(groups_a, groups_b, strict=True):
            pairs = match(points[rows_a], points[rows_b], gate_m).pairs
            found_a.append(rows_a[pairs[:, 0]])
            found_b.append(rows_b[pairs[:, 1]])
    return np.concatenate(found_a), np.concatenate(found_b)


def confirmations(detections: pa.Table, frames: pa.Table, gate_m: float) -> Confirmations:
    """Which detections another detector confirms within ``gate_m``, frame by frame."""
    result = Confirmations(np.zeros(detections.num_rows, np.bool_))
    if not detections.num_rows:
        return result
    ran = frames.filter(frames["available"])
    names = sorted(set(detections["recording"].to_pylist()) | set(ran["recording"].to_pylist()))
    codes = {name: code for code, name in enumerate(names)}
    keys = _frame_keys(detections, codes)
    recording = (keys >> 32).astype(np.int64)
    points = np.stack([detections[c].to_numpy() for c in ("x", "y", "z")], axis=1)
    method = np.array(detections["method"].to_pylist(), dtype=object)
    ran_method = np.array(ran["method"].to_pylist(), dtype=object)
    ran_keys = _frame_keys(ran, codes)
    methods = sorted(set(method.tolist()) | set(ran_method.tolist()))
    rows_of = {m: np.flatnonzero(method == m) for m in methods}
    ran_on = {m: np.union1d(ran_keys[ran_method == m], keys[rows_of[m]]) for m in methods}

    def add(which: int, mine: str, other: str, rows: npt.NDArray[np.int64]) -> None:
        per_recording = np.bincount(recording[rows], minlength=len(names))
        for code in np.flatnonzero(per_recording).tolist():
            counts = result.pairs.setdefault((names[code], mine, other), [0, 0])
            counts[which] += int(per_recording[code])

    for mine in methods:
        for other in methods:
            if other != mine:
                rows = rows_of[mine]
                add(0, mine, other, rows[np.isin(keys[rows], ran_on[other])])
    for first, mine in enumerate(methods):
        for other in methods[first + 1 :]:
            paired_a, paired_b = _gated_pairs(points, keys, rows_of[mine], rows_of[other], gate_m)
            add(1, mine, other, paired_a)
            add(1, other, mine, paired_b)
            result.confirmed[paired_a] = True
            result.confirmed[paired_b] = True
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
