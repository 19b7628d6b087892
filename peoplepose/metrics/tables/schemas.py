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
        ("floor", pa.string(), True),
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
        ("people", pa.int64(), False),
        ("frames_with_people", pa.int64(), False),
        ("people_per_frame", pa.float64(), True),
        ("people_max", pa.int64(), True),
        ("mean_confidence", pa.float64(), True),
        ("confirmed", pa.int64(), False),
        ("agreement", pa.float64(), True),
    ],
)

MATCHES_SCHEMA = _schema(
    "matches",
    [
        *_KEY,
        ("method", pa.string(), False),
        ("outcome", pa.string(), False),
        ("person_index", pa.int32(), True),
        ("truth_id", pa.int64(), True),
        ("distance_m", pa.float64(), True),
        ("confidence", pa.float32(), True),
        ("x", pa.float64(), True),
        ("y", pa.float64(), True),
        ("z", pa.float64(), True),
        ("truth_x", pa.float64(), True),
        ("truth_y", pa.float64(), True),
        ("truth_z", pa.float64(), True),
    ],
)

AGREEMENT_SCHEMA = _schema(
    "agreement",
    [
        ("recording", pa.string(), False),
        ("method", pa.string(), False),
        ("other", pa.string(), False),
        ("detections", pa.int64(), False),
        ("confirmed", pa.int64(), False),
        ("share", pa.float64(), True),
    ],
)

REVIEW_SCHEMA = _schema(
    "review",
    [
        ("recording", pa.string(), False),
        ("rank", pa.int32(), False),
        *_KEY[1:],
        ("score", pa.float64(), False),
        ("reasons", pa.string(), False),
        ("fusion_people", pa.int32(), True),
        ("others_people", pa.float64(), True),
        ("detections", pa.int32(), False),
        ("unconfirmed", pa.int32(), False),
        ("tracks_born", pa.int32(), False),
        ("tracks_ended", pa.int32(), False),
    ],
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
