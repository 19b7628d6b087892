"""Parquet I/O of a run's tables: atomic writes with the schema version, checked reads, and the
per-recording writer that keeps memory bounded."""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from peoplepose.atomicfile import AtomicOutput, atomic_path, atomic_replace, temporary_path
from peoplepose.errors import TableError, write_failed
from peoplepose.metrics.scoring import FrameMatch
from peoplepose.metrics.tables.rows import detection_rows, frame_row, match_rows
from peoplepose.metrics.tables.schemas import (
    FRAMES_SCHEMA,
    SCHEMA_VERSION,
    TABLE_KEY,
    TABLE_SCHEMAS,
    VERSION_KEY,
    Row,
    to_table,
)
from peoplepose.metrics.truth import Truth
from peoplepose.people import PeoplePoseList


def _with_version(table: pa.Table, name: str) -> pa.Table:
    metadata = dict(table.schema.metadata or {})
    metadata.update({VERSION_KEY: SCHEMA_VERSION.encode(), TABLE_KEY: name.encode()})
    return table.replace_schema_metadata(metadata)


def write_table(table: pa.Table, path: Path) -> None:
    """Write a table atomically (temporary file + rename) with the schema version metadata;
    raises OutputError naming ``path`` when it cannot be written."""
    path = Path(path)
    name = (table.schema.metadata or {}).get(TABLE_KEY, path.stem.encode()).decode()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise write_failed(path, err, "cannot write") from err
    with atomic_path(path) as tmp:
        pq.write_table(_with_version(table, name), tmp)


def read_table(path: Path, kind: str) -> pa.Table:
    """Read one of this package's tables, checking its schema version and columns.

    Raises FileNotFoundError when ``path`` is not a file, TableError when its schema version is
    missing or not this package's, it lacks a column of ``kind`` or it is not Parquet.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "no such file", str(path))
    try:
        with pq.ParquetFile(path) as parquet:
            table = parquet.read()
    except pa.ArrowInvalid as err:
        raise TableError(f"{path}: not a readable Parquet file ({err})") from err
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
    """Every ``DIR/<kind>/*.parquet`` of a run (or those of ``stems``) as one table (empty when
    there is none); raises what ``read_table`` raises for each."""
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
    """The detections, frames, truth and matches tables of one recording, in bounded memory.

    Rows are buffered and written as a row group every ``flush_rows`` rows; nothing appears
    at ``DIR/<kind>/<stem>.parquet`` until ``close()``; leaving the ``with`` block by an
    exception removes the temporary files.
    """

    def __init__(self, out_dir: Path, stem: str, flush_rows: int = 4_096) -> None:
        if flush_rows < 1:
            raise ValueError(f"flush_rows must be >= 1, but got {flush_rows}")
        kinds = ("detections", "frames", "truth", "matches")
        self.paths = {k: Path(out_dir) / k / f"{stem}.parquet" for k in kinds}
        self._parts: dict[str, _PartWriter] = {}
        try:
            for kind, path in self.paths.items():
                keep = kind == "frames"
                self._parts[kind] = _PartWriter(path, TABLE_SCHEMAS[kind], flush_rows, keep)
        except BaseException:
            self.abort()
            raise
        self._done = False

    def add_detections(self, rows: Iterable[Row]) -> None:
        """Add detection rows (see ``detection_rows``)."""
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
        scored: FrameMatch | None,
        runtime_ms: float,
        error: str | None = None,
    ) -> None:
        """One method's people on one frame, with its score against ``truth`` (None when the
        frame has no truth or the method did not run; see ``scoring.score_people``): its
        detection rows, its frame row and, when scored, its match rows."""
        self.add_detections(detection_rows(recording, frame_index, stamp_ns, people))
        if scored is not None and truth is not None:
            rows = match_rows(recording, frame_index, stamp_ns, people, truth, scored)
            self._parts["matches"].add(rows)
        self.add_frame(
            frame_row(
                recording,
                frame_index,
                stamp_ns,
                people.method,
                people,
                None if scored is None else scored.score,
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
    """Frames tables (files, all of which must exist, or a table) as one frames table; raises
    what ``read_table`` raises for each file."""
    if isinstance(frames_tables, pa.Table):
        return frames_tables.select(FRAMES_SCHEMA.names).cast(FRAMES_SCHEMA)
    if not frames_tables:
        return FRAMES_SCHEMA.empty_table()
    return pa.concat_tables([read_table(Path(p), "frames") for p in frames_tables])
