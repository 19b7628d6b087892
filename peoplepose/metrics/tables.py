"""Parquet tables of a run: explicit schemas, a schema version in the metadata, atomic writes.

``DIR/detections/<stem>.parquet`` has one row per detection, ``DIR/frames/<stem>.parquet`` one
row per frame and detector, ``DIR/truth/<stem>.parquet`` one row per true person and frame, and
``DIR/summary.parquet`` one row per recording and detector plus ``ALL`` rows per detector.
Ratios (accuracy, hit_rate, ...) are fractions in 0..1, null when their denominator is zero.
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from peoplepose.atomicfile import AtomicOutput, atomic_path, atomic_replace, temporary_path
from peoplepose.errors import TableError, write_failed
from peoplepose.methods import METHOD_ORDER
from peoplepose.metrics.counts import FrameScore, Totals, score_frame
from peoplepose.metrics.track_scores import combine_scores
from peoplepose.metrics.tracking import TrackingScores
from peoplepose.metrics.truth import Truth
from peoplepose.people import PeoplePoseList

SCHEMA_VERSION = "1"
VERSION_KEY = b"peoplepose.schema_version"
TABLE_KEY = b"peoplepose.table"
ALL = "ALL"
Row = dict[str, Any]


def _schema(name: str, fields: Sequence[tuple[str, pa.DataType, bool]]) -> pa.Schema:
    metadata = {VERSION_KEY: SCHEMA_VERSION.encode(), TABLE_KEY: name.encode()}
    return pa.schema([pa.field(n, t, nullable=null) for n, t, null in fields], metadata=metadata)


_KEY = [
    ("recording", pa.string(), False),
    ("frame_index", pa.int64(), False),
    ("stamp_ns", pa.int64(), False),
]

DETECTIONS_SCHEMA = _schema(
    "detections",
    [
        *_KEY,
        ("method", pa.string(), False),
        ("person_index", pa.int32(), False),
        ("x", pa.float64(), False),
        ("y", pa.float64(), False),
        ("z", pa.float64(), False),
        ("confidence", pa.float32(), False),
        ("bbox_x", pa.int32(), False),
        ("bbox_y", pa.int32(), False),
        ("bbox_w", pa.int32(), False),
        ("bbox_h", pa.int32(), False),
        ("mask_pixels", pa.int64(), False),
        ("std_dev", pa.float32(), False),
        ("track_id", pa.string(), True),
        ("person_name", pa.string(), False),
        ("attributes", pa.string(), False),
    ],
)

FRAMES_SCHEMA = _schema(
    "frames",
    [
        *_KEY,
        ("method", pa.string(), False),
        ("n_detections", pa.int32(), True),
        ("n_truth", pa.int32(), True),
        ("tp", pa.int32(), True),
        ("fp", pa.int32(), True),
        ("fn", pa.int32(), True),
        ("tn", pa.int32(), True),
        ("runtime_ms", pa.float64(), False),
        ("available", pa.bool_(), False),
        ("truth_source", pa.string(), True),
        ("error_sum_m", pa.float64(), True),
        ("status", pa.string(), False),
        ("error", pa.string(), True),
    ],
)

TRUTH_SCHEMA = _schema(
    "truth",
    [
        *_KEY,
        ("truth_id", pa.int64(), False),
        ("x", pa.float64(), False),
        ("y", pa.float64(), False),
        ("z", pa.float64(), False),
        ("source", pa.string(), False),
    ],
)

SUMMARY_SCHEMA = _schema(
    "summary",
    [
        ("recording", pa.string(), False),
        ("method", pa.string(), False),
        ("frames", pa.int64(), False),
        ("tp", pa.int64(), True),
        ("tn", pa.int64(), True),
        ("fp", pa.int64(), True),
        ("fn", pa.int64(), True),
        ("accuracy", pa.float64(), True),
        ("hit_rate", pa.float64(), True),
        ("precision", pa.float64(), True),
        ("recall", pa.float64(), True),
        ("f1", pa.float64(), True),
        ("mean_error_m", pa.float64(), True),
        ("fps", pa.float64(), True),
        ("status", pa.string(), False),
        ("error", pa.string(), True),
        ("truth_source", pa.string(), True),
        ("frames_scored", pa.int64(), False),
        ("frames_run", pa.int64(), False),
        ("runtime_ms", pa.float64(), False),
        ("error_sum_m", pa.float64(), False),
        ("gate_m", pa.float64(), True),
        ("mota", pa.float64(), True),
        ("motp_m", pa.float64(), True),
        ("id_switches", pa.int64(), True),
        ("idf1", pa.float64(), True),
    ],
)

TABLE_SCHEMAS = {
    "detections": DETECTIONS_SCHEMA,
    "frames": FRAMES_SCHEMA,
    "truth": TRUTH_SCHEMA,
    "summary": SUMMARY_SCHEMA,
}


def method_key(method: str) -> tuple[int, str]:
    """Sort key: the paper's detector order, then the rest by name."""
    return (METHOD_ORDER.index(method) if method in METHOD_ORDER else len(METHOD_ORDER), method)


def to_table(rows: Sequence[Row], schema: pa.Schema) -> pa.Table:
    """Rows as a table of ``schema``; a null in a non-nullable column raises ValueError."""
    table = pa.Table.from_pylist(list(rows), schema=schema)
    for field in schema:
        if not field.nullable and table.column(field.name).null_count:
            msg = f"column {field.name!r} of table {schema.metadata[TABLE_KEY]!r} must not be null"
            raise ValueError(msg)
    return table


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
    message of a detector exception on this frame. ``n_truth`` defaults to TP + FN.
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
    }


def _with_version(table: pa.Table, name: str) -> pa.Table:
    metadata = dict(table.schema.metadata or {})
    metadata.update({VERSION_KEY: SCHEMA_VERSION.encode(), TABLE_KEY: name.encode()})
    return table.replace_schema_metadata(metadata)


def write_table(table: pa.Table, path: Path) -> None:
    """Write a table atomically (temporary file + rename) with the schema version metadata."""
    path = Path(path)
    name = (table.schema.metadata or {}).get(TABLE_KEY, path.stem.encode()).decode()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise write_failed(path, err, "cannot write") from err
    with atomic_path(path) as tmp:
        pq.write_table(_with_version(table, name), tmp)


def read_table(path: Path, kind: str) -> pa.Table:
    """Read one of this package's tables, checking its schema version and columns."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "no such file", str(path))
    with pq.ParquetFile(path) as parquet:
        table = parquet.read()
    version = (table.schema.metadata or {}).get(VERSION_KEY)
    if version is None:
        raise TableError(f"{path}: no {VERSION_KEY.decode()} in the file metadata")
    if version.decode() != SCHEMA_VERSION:
        msg = f"{path}: schema version {version.decode()!r}, expected {SCHEMA_VERSION!r}"
        raise TableError(msg)
    schema = TABLE_SCHEMAS[kind]
    missing = [n for n in schema.names if n not in table.column_names]
    if missing:
        raise TableError(f"{path}: {kind} table lacks columns {missing}")
    return table.select(schema.names).cast(schema)


def read_tables(out_dir: Path, kind: str, stems: Iterable[str] | None = None) -> pa.Table:
    """Every ``DIR/<kind>/*.parquet`` of a run (or those of ``stems``) as one table."""
    if stems is None:
        paths = sorted((Path(out_dir) / kind).glob("*.parquet"))
    else:
        paths = [p for s in stems if (p := Path(out_dir) / kind / f"{s}.parquet").exists()]
    if not paths:
        return TABLE_SCHEMAS[kind].empty_table()
    return pa.concat_tables([read_table(p, kind) for p in paths])


class _PartWriter:
    """One table written in row groups to a temporary file, renamed into place on close."""

    def __init__(self, path: Path, schema: pa.Schema, flush_rows: int, keep: bool = False) -> None:
        self.path, self.schema, self.flush_rows = path, schema, flush_rows
        self.kept: list[pa.Table] | None = [] if keep else None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self.tmp = temporary_path(path)
            self.writer = pq.ParquetWriter(self.tmp, schema)
        except OSError as err:
            raise write_failed(path, err, "cannot write") from err
        self.rows: list[Row] = []

    def add(self, rows: Iterable[Row]) -> None:
        self.rows.extend(rows)
        if len(self.rows) >= self.flush_rows:
            self.flush()

    def flush(self) -> None:
        if self.rows:
            table = to_table(self.rows, self.schema)
            self.rows = []
            if self.kept is not None:
                self.kept.append(table)
            try:
                self.writer.write_table(table)
            except OSError as err:
                raise write_failed(self.path, err) from err

    def close(self) -> None:
        self.flush()
        try:
            self.writer.close()
            atomic_replace(self.tmp, self.path)
        except OSError as err:
            raise write_failed(self.path, err) from err

    def abort(self) -> None:
        with contextlib.suppress(OSError, pa.ArrowException):
            self.writer.close()
        self.tmp.unlink(missing_ok=True)


class TableWriter(AtomicOutput):
    """The detections, frames and truth tables of one recording, in bounded memory.

    Rows are buffered and written as a row group every ``flush_rows`` rows; nothing appears
    at ``DIR/<kind>/<stem>.parquet`` until ``close()``; leaving the ``with`` block by an
    exception removes the temporary files.
    """

    def __init__(self, out_dir: Path, stem: str, flush_rows: int = 4_096) -> None:
        if flush_rows < 1:
            raise ValueError(f"flush_rows must be >= 1, but got {flush_rows}")
        self.paths = {k: Path(out_dir) / k / f"{stem}.parquet" for k in ("detections", "frames")}
        self.paths["truth"] = Path(out_dir) / "truth" / f"{stem}.parquet"
        self._parts: dict[str, _PartWriter] = {}
        try:
            for kind, path in self.paths.items():
                keep = kind == "frames"
                self._parts[kind] = _PartWriter(path, TABLE_SCHEMAS[kind], flush_rows, keep)
        except BaseException:
            self.abort()
            raise
        self._done = False
        self.tracked = False

    def add_detections(self, rows: Iterable[Row]) -> None:
        """Add detection rows (see ``detection_rows``); ``tracked`` tells whether one of them
        has a ``track_id`` (what ``track_scores.tracked_recordings`` looks for)."""
        rows = list(rows)
        self.tracked = self.tracked or any(row["track_id"] is not None for row in rows)
        self._parts["detections"].add(rows)

    def add_frame(self, row: Row) -> None:
        """Add one frame row (see ``frame_row``)."""
        self._parts["frames"].add([row])

    def add_truth(self, rows: Iterable[Row]) -> None:
        """Add truth rows (see ``truth_rows``)."""
        self._parts["truth"].add(rows)

    def add_result(
        self,
        recording: str,
        frame_index: int,
        stamp_ns: int,
        people: PeoplePoseList,
        truth: Truth | None,
        runtime_ms: float,
        gate_m: float,
        error: str | None = None,
    ) -> None:
        """One method's people on one frame: scored against ``truth`` when the method ran and
        the frame has truth, then its detection rows and its frame row."""
        score = None
        if truth is not None and people.available:
            score = score_frame(truth.positions, people.positions(), gate_m)
        self.add_detections(detection_rows(recording, frame_index, stamp_ns, people))
        self.add_frame(
            frame_row(
                recording,
                frame_index,
                stamp_ns,
                people.method,
                people,
                score,
                runtime_ms,
                None if truth is None else truth.source,
                error,
                n_truth=None if truth is None else len(truth.positions),
            )
        )

    def close(self) -> dict[str, Path]:
        """Write what is left and rename every table into place; returns their paths."""
        if not self._done:
            self._done = True
            try:
                for part in self._parts.values():
                    part.close()
            except BaseException:
                self._abort_parts()
                raise
        return dict(self.paths)

    def frames_table(self) -> pa.Table:
        """The frame rows written so far, as one table (what the frames file holds)."""
        kept = self._parts["frames"].kept
        assert kept is not None
        return pa.concat_tables(kept) if kept else FRAMES_SCHEMA.empty_table()

    def abort(self) -> None:
        """Drop the temporary files; the final paths are left as they were."""
        self._done = True
        self._abort_parts()

    def _abort_parts(self) -> None:
        for part in self._parts.values():
            part.abort()


def read_frames(frames_tables: Sequence[Path] | pa.Table) -> pa.Table:
    """Frames tables (files, all of which must exist, or a table) as one frames table."""
    if isinstance(frames_tables, pa.Table):
        return frames_tables.select(FRAMES_SCHEMA.names).cast(FRAMES_SCHEMA)
    if not frames_tables:
        return FRAMES_SCHEMA.empty_table()
    return pa.concat_tables([read_table(Path(p), "frames") for p in frames_tables])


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
) -> Row:
    scored = totals.frames > 0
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
) -> pa.Table:
    """The summary: one row per recording and method from the frames tables, plus ALL rows.

    ``tracking`` adds the CLEAR-MOT scores of the (recording, method) pairs that have tracks.

    ``statuses`` maps a recording to (``ok`` | ``failed`` | ``partial``, error); a recording
    missing there is ``ok``, one missing from the frames gets a row per method of the run with
    no frames. A method with failed frames in an ``ok`` recording is ``partial``, and its error
    names the first failure. Frames the
    method could not run on count neither as negatives nor as scored frames.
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
            **{
                c: pc.if_else(scored, frames[c], None)
                for c in ("tp", "tn", "fp", "fn", "error_sum_m")
            },
        }
    )
    sums = ["scored", "ran", "runtime", "tp", "tn", "fp", "fn", "error_sum_m"]
    grouped = work.group_by(["recording", "method"]).aggregate(
        [("recording", "count"), *((c, "sum") for c in sums), ("truth_source", "distinct")]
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
    for recording in recordings:
        for method in methods:
            group = per_group.get((recording, method))
            status = statuses.get(recording, ("ok", None))
            totals, n_frames, source = Totals(), 0, None
            if group is not None:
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
                _summary_row(recording, method, n_frames, totals, status, source, gate_m, scores)
            )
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
            _summary_row(ALL, method, n_frames, totals, status, _sources(sources), gate_m, combined)
        )
    return to_table(rows, SUMMARY_SCHEMA)


PartWriter = TableWriter  # the name the pipeline's slice workers use
