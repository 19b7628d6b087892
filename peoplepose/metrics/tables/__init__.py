"""The run's Parquet tables: schemas, rows, Parquet I/O and the summary."""

from peoplepose.metrics.tables.parquet import (
    TableWriter,
    read_frames,
    read_table,
    read_tables,
    write_table,
)
from peoplepose.metrics.tables.rows import detection_rows, frame_row, match_rows, truth_rows
from peoplepose.metrics.tables.schemas import (
    AGREEMENT_SCHEMA,
    ALL,
    DETECTIONS_SCHEMA,
    FRAMES_SCHEMA,
    MATCHES_SCHEMA,
    REVIEW_SCHEMA,
    SCHEMA_VERSION,
    SUMMARY_SCHEMA,
    TABLE_KEY,
    TABLE_SCHEMAS,
    TRUTH_SCHEMA,
    VERSION_KEY,
    Row,
    method_key,
    to_table,
)
from peoplepose.metrics.tables.summary import summarize

__all__ = [
    "AGREEMENT_SCHEMA",
    "ALL",
    "DETECTIONS_SCHEMA",
    "FRAMES_SCHEMA",
    "MATCHES_SCHEMA",
    "REVIEW_SCHEMA",
    "SCHEMA_VERSION",
    "SUMMARY_SCHEMA",
    "TABLE_KEY",
    "TABLE_SCHEMAS",
    "TRUTH_SCHEMA",
    "VERSION_KEY",
    "Row",
    "TableWriter",
    "detection_rows",
    "frame_row",
    "match_rows",
    "method_key",
    "read_frames",
    "read_table",
    "read_tables",
    "summarize",
    "to_table",
    "truth_rows",
    "write_table",
]
