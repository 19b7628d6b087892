"""The Parquet schemas of a run's tables: columns, types, nullability, the schema version.

``DIR/detections/<stem>.parquet`` has one row per detection, ``DIR/frames/<stem>.parquet`` one
row per frame and detector, ``DIR/truth/<stem>.parquet`` one row per true person and frame, and
``DIR/summary.parquet`` one row per recording and detector plus ``ALL`` rows per detector.
Ratios (accuracy, hit_rate, ...) are fractions in 0..1, null when their denominator is zero.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pyarrow as pa

from peoplepose.methods import METHOD_ORDER

SCHEMA_VERSION = "1"
VERSION_KEY = b"peoplepose.schema_version"
TABLE_KEY = b"peoplepose.table"
ALL = "ALL"
Row = dict[str, Any]


def _required(kind: pa.DataType, *names: str) -> list[pa.Field]:
    """Columns of type ``kind`` that are never null."""
    return [pa.field(name, kind, nullable=False) for name in names]


def _nullable(kind: pa.DataType, *names: str) -> list[pa.Field]:
    """Columns of type ``kind`` that are null where they do not apply."""
    return [pa.field(name, kind, nullable=True) for name in names]


def _schema(name: str, *columns: list[pa.Field]) -> pa.Schema:
    """Table ``name``'s schema: the columns in order, the table name and schema version."""
    metadata = {VERSION_KEY: SCHEMA_VERSION.encode(), TABLE_KEY: name.encode()}
    return pa.schema([field for group in columns for field in group], metadata=metadata)


_KEY = _required(pa.string(), "recording") + _required(pa.int64(), "frame_index", "stamp_ns")


def _per_frame(name: str, *columns: list[pa.Field]) -> pa.Schema:
    """The schema of a table of frames' rows: the frame's key (``_KEY``) first."""
    return _schema(name, _KEY, *columns)


DETECTIONS_SCHEMA = _per_frame(
    "detections",
    _required(pa.string(), "method"),
    _required(pa.int32(), "person_index"),
    _required(pa.float64(), "x", "y", "z"),
    _required(pa.float32(), "confidence"),
    _required(pa.int32(), "bbox_x", "bbox_y", "bbox_w", "bbox_h"),
    _required(pa.int64(), "mask_pixels"),
    _required(pa.float32(), "std_dev"),
    _nullable(pa.string(), "track_id"),
    _required(pa.string(), "person_name", "attributes"),
)

FRAMES_SCHEMA = _per_frame(
    "frames",
    _required(pa.string(), "method"),
    _nullable(pa.int32(), "n_detections", "n_truth", "tp", "fp", "fn", "tn"),
    _required(pa.float64(), "runtime_ms"),
    _required(pa.bool_(), "available"),
    _nullable(pa.string(), "truth_source"),
    _nullable(pa.float64(), "error_sum_m"),
    _required(pa.string(), "status"),
    _nullable(pa.string(), "error", "floor"),
)

TRUTH_SCHEMA = _per_frame(
    "truth",
    _required(pa.int64(), "truth_id"),
    _required(pa.float64(), "x", "y", "z"),
    _required(pa.string(), "source"),
)

SUMMARY_SCHEMA = _schema(
    "summary",
    _required(pa.string(), "recording", "method"),
    _required(pa.int64(), "frames"),
    _nullable(pa.int64(), "tp", "tn", "fp", "fn"),
    _nullable(pa.float64(), "accuracy", "hit_rate", "precision", "recall", "f1"),
    _nullable(pa.float64(), "mean_error_m", "fps"),
    _required(pa.string(), "status"),
    _nullable(pa.string(), "error", "truth_source"),
    _required(pa.int64(), "frames_scored", "frames_run"),
    _required(pa.float64(), "runtime_ms", "error_sum_m"),
    _nullable(pa.float64(), "gate_m", "mota", "motp_m"),
    _nullable(pa.int64(), "id_switches"),
    _nullable(pa.float64(), "idf1"),
    _required(pa.int64(), "people", "frames_with_people"),
    _nullable(pa.float64(), "people_per_frame"),
    _nullable(pa.int64(), "people_max"),
    _nullable(pa.float64(), "mean_confidence"),
    _required(pa.int64(), "confirmed"),
    _nullable(pa.float64(), "agreement"),
)

MATCHES_SCHEMA = _per_frame(
    "matches",
    _required(pa.string(), "method", "outcome"),
    _nullable(pa.int32(), "person_index"),
    _nullable(pa.int64(), "truth_id"),
    _nullable(pa.float64(), "distance_m"),
    _nullable(pa.float32(), "confidence"),
    _nullable(pa.float64(), "x", "y", "z", "truth_x", "truth_y", "truth_z"),
)

AGREEMENT_SCHEMA = _schema(
    "agreement",
    _required(pa.string(), "recording", "method", "other"),
    _required(pa.int64(), "detections", "confirmed"),
    _nullable(pa.float64(), "share"),
)

REVIEW_SCHEMA = _schema(
    "review",
    _KEY[:1],
    _required(pa.int32(), "rank"),
    _KEY[1:],
    _required(pa.float64(), "score"),
    _required(pa.string(), "reasons"),
    _nullable(pa.int32(), "fusion_people"),
    _nullable(pa.float64(), "others_people"),
    _required(pa.int32(), "detections", "unconfirmed", "tracks_born", "tracks_ended"),
)

TABLE_SCHEMAS = {
    "detections": DETECTIONS_SCHEMA,
    "frames": FRAMES_SCHEMA,
    "truth": TRUTH_SCHEMA,
    "summary": SUMMARY_SCHEMA,
    "matches": MATCHES_SCHEMA,
    "agreement": AGREEMENT_SCHEMA,
    "review": REVIEW_SCHEMA,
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
