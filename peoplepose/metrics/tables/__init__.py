"""The run's Parquet tables: schemas, rows, Parquet I/O and the summary."""

from peoplepose.metrics.tables.parquet import (
    TableWriter,
    read_frames,
    read_table,
    read_tables,
    write_table,
)
from peoplepose.metrics.tables.rows import detection_rows, frame_row, truth_rows
from peoplepose.metrics.tables.schemas import (
    ALL,
    DETECTIONS_SCHEMA,
    FRAMES_SCHEMA,
    METHOD_ORDER,
    SCHEMA_VERSION,
    SUMMARY_SCHEMA,
    TABLE_KEY,
    TABLE_SCHEMAS,
    TRUTH_SCHEMA,
    VERSION_KEY,
    Row,
    TableError,
    method_key,
    to_table,
)
from peoplepose.metrics.tables.summary import summarize

__all__ = [
    "ALL",
    "DETECTIONS_SCHEMA",
    "FRAMES_SCHEMA",
    "METHOD_ORDER",
    "SCHEMA_VERSION",
    "SUMMARY_SCHEMA",
    "TABLE_KEY",
    "TABLE_SCHEMAS",
    "TRUTH_SCHEMA",
    "VERSION_KEY",
    "Row",
    "TableError",
    "TableWriter",
    "detection_rows",
    "frame_row",
    "method_key",
    "read_frames",
    "read_table",
    "read_tables",
    "summarize",
    "to_table",
    "truth_rows",
    "write_table",
]
