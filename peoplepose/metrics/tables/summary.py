"""The run summary: one row per recording and detector from the frames tables, plus ALL rows."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc

from peoplepose.metrics.counts import PeopleStats, Totals
from peoplepose.metrics.tables.parquet import read_frames
from peoplepose.metrics.tables.schemas import ALL, SUMMARY_SCHEMA, Row, method_key, to_table
from peoplepose.metrics.track_scores import combine_scores
from peoplepose.metrics.tracking import TrackingScores


def _first_errors(frames: pa.Table) -> dict[tuple[str, str], tuple[int, str]]:
    failed = frames.filter(pc.is_valid(frames["error"])).select(["recording", "method", "error"])
    found: dict[tuple[str, str], tuple[int, str]] = {}
    for row in failed.to_pylist():
        key = (row["recording"], row["method"])
        count, first = found.get(key, (0, row["error"]))
        found[key] = (count + 1, first)
    return found


def _summary_row(
    recording: str,
    method: str,
    frames: int,
    totals: Totals,
    status: tuple[str, str | None],
    truth_source: str | None,
    gate_m: float | None,
    tracking: TrackingScores | None = None,
    seen: PeopleStats | None = None,
) -> Row:
    scored = totals.frames > 0
    seen = seen or PeopleStats()
    return {
        "recording": recording,
        "method": method,
        "frames": frames,
        "tp": totals.tp if scored else None,
        "tn": totals.tn if scored else None,
        "fp": totals.fp if scored else None,
        "fn": totals.fn if scored else None,
        "accuracy": totals.accuracy,
        "hit_rate": totals.hit_rate,
        "precision": totals.precision,
        "recall": totals.recall,
        "f1": totals.f1,
        "mean_error_m": totals.mean_error_m,
        "fps": totals.fps,
        "status": status[0],
        "error": status[1],
        "truth_source": truth_source,
        "frames_scored": totals.frames,
        "frames_run": totals.frames_run,
        "runtime_ms": totals.runtime_ms,
        "error_sum_m": totals.error_sum,
        "gate_m": gate_m,
        "mota": None if tracking is None else tracking.mota,
        "motp_m": None if tracking is None else tracking.motp_m,
        "id_switches": None if tracking is None else tracking.id_switches,
        "idf1": None if tracking is None else tracking.idf1,
        "people": seen.people,
        "frames_with_people": seen.frames_with_people,
        "people_per_frame": seen.people / totals.frames_run if totals.frames_run else None,
        "people_max": seen.people_max,
        "mean_confidence": seen.confidence_sum / seen.people if seen.people else None,
        "confirmed": seen.confirmed,
        "agreement": seen.confirmed / seen.people if seen.people else None,
    }


def _sources(values: Iterable[str | None]) -> str | None:
    found = sorted({part for v in values if v for part in v.split("+")})
    return "+".join(found) if found else None


def _status_of_all(statuses: Sequence[str]) -> str:
    if all(s == "ok" for s in statuses):
        return "ok"
    return "failed" if all(s == "failed" for s in statuses) else "partial"


def summarize(
    frames_tables: Sequence[Path] | pa.Table,
    statuses: Mapping[str, tuple[str, str | None]],
    gate_m: float | None = None,
    tracking: Mapping[tuple[str, str], TrackingScores] | None = None,
    people: Mapping[tuple[str, str], PeopleStats] | None = None,
) -> pa.Table:
    """The summary: one row per recording and method from the frames tables, plus ALL rows.

    ``tracking`` adds the CLEAR-MOT scores of the (recording, method) pairs that have tracks;
    ``people`` (see ``agreement.people_stats``) the mean confidence and the detections another
    detector confirms. The people counts per frame come from the frames tables.

    ``statuses`` maps a recording to (``ok`` | ``failed`` | ``partial``, error); a recording
    missing there is ``ok``, one missing from the frames gets a row per method of the run with
    no frames. A method with failed frames in an ``ok`` recording is ``partial``, and its error
    names the first failure. Frames the
    method could not run on count neither as negatives nor as scored frames. Raises ValueError
    when ``gate_m`` is NaN, and what ``read_frames`` raises for the frames tables.
    """
    if gate_m is not None and math.isnan(gate_m):
        raise ValueError("gate_m must not be NaN")
    frames = read_frames(frames_tables).combine_chunks()  # sums must not depend on chunking
    ran = frames["available"]
    scored = pc.and_(ran, pc.is_valid(frames["tp"]))
    work = pa.table(
        {
            "recording": frames["recording"],
            "method": frames["method"],
            "scored": pc.cast(scored, pa.int64()),
            "ran": pc.cast(ran, pa.int64()),
            "runtime": pc.if_else(ran, frames["runtime_ms"], 0.0),
            "truth_source": frames["truth_source"],
            "seen": pc.if_else(ran, frames["n_detections"], None),
            "anyone": pc.cast(pc.and_(ran, pc.greater(frames["n_detections"], 0)), pa.int64()),
            **{
                c: pc.if_else(scored, frames[c], None)
                for c in ("tp", "tn", "fp", "fn", "error_sum_m")
            },
        }
    )
    sums = ["scored", "ran", "runtime", "tp", "tn", "fp", "fn", "error_sum_m", "seen", "anyone"]
    grouped = work.group_by(["recording", "method"]).aggregate(
        [
            ("recording", "count"),
            *((c, "sum") for c in sums),
            ("seen", "max"),
            ("truth_source", "distinct"),
        ]
    )
    errors = _first_errors(frames)
    per_group: dict[tuple[str, str], Row] = {
        (g["recording"], g["method"]): g for g in grouped.to_pylist()
    }
    methods = sorted({m for _, m in per_group}, key=method_key)
    recordings = sorted({r for r, _ in per_group} | set(statuses))
    rows: list[Row] = []
    overall: dict[str, tuple[Totals, int, list[str], list[str | None]]] = {
        m: (Totals(), 0, [], []) for m in methods
    }
    overall_seen = {m: PeopleStats() for m in methods}
    for recording in recordings:
        for method in methods:
            group = per_group.get((recording, method))
            status = statuses.get(recording, ("ok", None))
            totals, n_frames, source, seen = Totals(), 0, None, PeopleStats()
            if group is not None:
                known = (people or {}).get((recording, method), PeopleStats())
                seen = PeopleStats(
                    people=group["seen_sum"] or 0,
                    confidence_sum=known.confidence_sum,
                    confirmed=known.confirmed,
                    frames_with_people=group["anyone_sum"] or 0,
                    people_max=group["seen_max"],
                )
                totals = Totals(
                    tp=group["tp_sum"] or 0,
                    tn=group["tn_sum"] or 0,
                    fp=group["fp_sum"] or 0,
                    fn=group["fn_sum"] or 0,
                    frames=group["scored_sum"] or 0,
                    error_sum=group["error_sum_m_sum"] or 0.0,
                    frames_run=group["ran_sum"] or 0,
                    runtime_ms=group["runtime_sum"] or 0.0,
                )
                n_frames = group["recording_count"]
                source = _sources(group["truth_source_distinct"])
            if (recording, method) in errors and status[1] is None:
                count, first = errors[(recording, method)]
                state = "partial" if status[0] == "ok" else status[0]
                status = (state, f"{count} of {n_frames} frames failed; first: {first}")
            scores = tracking.get((recording, method)) if tracking else None
            rows.append(
                _summary_row(
                    recording, method, n_frames, totals, status, source, gate_m, scores, seen
                )
            )
            overall_seen[method].merge(seen)
            run_totals, run_frames, run_statuses, run_sources = overall[method]
            run_totals.merge(totals)
            run_statuses.append(status[0])
            run_sources.append(source)
            overall[method] = (run_totals, run_frames + n_frames, run_statuses, run_sources)
    for method, (totals, n_frames, method_statuses, sources) in overall.items():
        status = (_status_of_all(method_statuses), None)
        method_scores = [v for (_, m), v in (tracking or {}).items() if m == method]
        combined = combine_scores(method_scores) if method_scores else None
        rows.append(
            _summary_row(
                ALL,
                method,
                n_frames,
                totals,
                status,
                _sources(sources),
                gate_m,
                combined,
                overall_seen[method],
            )
        )
    return to_table(rows, SUMMARY_SCHEMA)
