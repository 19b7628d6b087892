"""The Parquet tables: schemas and version, readers, summary sums, atomic writes."""

from __future__ import annotations

import math
from pathlib import Path

import duckdb
import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from peoplepose.errors import TableError
from peoplepose.metrics.counts import score_frame
from peoplepose.metrics.tables import (
    ALL,
    DETECTIONS_SCHEMA,
    FRAMES_SCHEMA,
    SUMMARY_SCHEMA,
    VERSION_KEY,
    TableWriter,
    frame_row,
    read_table,
    summarize,
    to_table,
    write_table,
)
from peoplepose.people import PeoplePose, PeoplePoseList

COUNTS = ("tp", "tn", "fp", "fn")


def test_tables_carry_the_schema_version(run_dir: Path) -> None:
    for path in [run_dir / "summary.parquet", *run_dir.glob("*/*.parquet")]:
        metadata = pq.read_schema(path).metadata
        assert metadata[VERSION_KEY] == b"1", path
    assert pq.read_schema(run_dir / "frames" / "lab.parquet").names == FRAMES_SCHEMA.names
    assert pq.read_schema(run_dir / "detections" / "lab.parquet").names == DETECTIONS_SCHEMA.names


def test_tables_read_with_pyarrow_polars_and_duckdb(run_dir: Path) -> None:
    frames = pq.read_table(run_dir / "frames" / "lab.parquet")
    assert frames.num_rows == 3 * 3
    detections = pl.read_parquet(run_dir / "detections" / "*.parquet")
    per_method = dict(detections.group_by("method").len().iter_rows())
    assert per_method == {"multimask": 4, "hog": 4, "face": 2}
    lab_mask = detections.filter((pl.col("recording") == "lab") & (pl.col("method") == "multimask"))
    assert lab_mask["track_id"].to_list() == ["t1", "t2", "t1"]
    assert lab_mask["mask_pixels"].min() > 10_000  # type: ignore[operator]
    summary = str(run_dir / "summary.parquet")
    rows = duckdb.sql(
        f"SELECT tp, tn, accuracy FROM '{summary}' WHERE recording = 'lab' AND method = 'multimask'"
    ).fetchall()
    assert rows == [(3, 1, 1.0)]


def test_summary_counts_are_the_sums_over_frames(run_dir: Path) -> None:
    frames = pl.read_parquet(run_dir / "frames" / "*.parquet")
    summary = pl.read_parquet(run_dir / "summary.parquet")
    sums = (
        frames.filter(pl.col("available"))
        .group_by("recording", "method")
        .agg(*(pl.col(c).sum() for c in COUNTS), pl.len().alias("ran"))
    )
    joined = summary.join(sums, on=["recording", "method"], suffix="_frames")
    assert joined.height == 2 * 3
    for column in COUNTS:
        assert joined[column].to_list() == joined[f"{column}_frames"].to_list()
    assert joined["frames_run"].to_list() == joined["ran"].to_list()


def test_all_rows_are_the_sums_of_the_recording_rows(run_dir: Path) -> None:
    summary = pl.read_parquet(run_dir / "summary.parquet")
    parts = (
        summary.filter(pl.col("recording") != ALL)
        .group_by("method")
        .agg(*(pl.col(c).sum() for c in (*COUNTS, "frames", "frames_scored", "frames_run")))
    )
    overall = summary.filter(pl.col("recording") == ALL).join(parts, on="method", suffix="_sum")
    assert overall.height == 3
    for column in (*COUNTS, "frames", "frames_scored", "frames_run"):
        assert overall[column].to_list() == overall[f"{column}_sum"].to_list()
    row = overall.filter(pl.col("method") == "multimask").row(0, named=True)
    assert row["accuracy"] == pytest.approx(
        (row["tp"] + row["tn"]) / (row["tp"] + row["tn"] + row["fp"] + row["fn"])
    )
    assert row["status"] == "partial"  # the failed recording is part of the run


def test_unavailable_frames_are_neither_negatives_nor_scored(run_dir: Path) -> None:
    summary = pl.read_parquet(run_dir / "summary.parquet")
    face = summary.filter((pl.col("recording") == "lab") & (pl.col("method") == "face"))
    row = face.row(0, named=True)
    assert (row["frames"], row["frames_run"], row["frames_scored"]) == (3, 2, 2)
    assert (row["tp"], row["tn"], row["fp"], row["fn"]) == (0, 1, 1, 2)
    frames = pl.read_parquet(run_dir / "frames" / "lab.parquet")
    off = frames.filter((pl.col("method") == "face") & ~pl.col("available")).row(0, named=True)
    assert (off["tp"], off["tn"], off["status"], off["n_truth"]) == (None, None, "unavailable", 1)


def test_failed_recording_gets_rows_without_frames(run_dir: Path) -> None:
    summary = pl.read_parquet(run_dir / "summary.parquet")
    broken = summary.filter(pl.col("recording") == "broken")
    assert broken.height == 3
    assert set(broken["status"]) == {"failed"}
    assert broken["frames"].to_list() == [0, 0, 0]
    assert broken["tp"].null_count() == 3
    assert broken["error"][0] == "broken.mcap: truncated"


def _row(index: int, method: str = "m", error: str | None = None) -> dict[str, object]:
    people = PeoplePoseList(method, [PeoplePose((0.0, 0.0, 2.0))])
    score = score_frame(np.array([[0.0, 0.0, 2.1]]), people.positions())
    return frame_row("r", index, index, method, people, score, 5.0, "labels", error)


def test_frame_errors_make_the_method_partial_and_are_not_scored() -> None:
    table = to_table([_row(0), _row(1, error="DetectorError: boom"), _row(2)], FRAMES_SCHEMA)
    row = summarize(table, {}).to_pylist()[0]
    assert (row["status"], row["frames_scored"], row["tp"], row["frames"]) == ("partial", 2, 2, 3)
    assert row["error"] == "1 of 3 frames failed; first: DetectorError: boom"
    assert row["mean_error_m"] == pytest.approx(0.1)
    assert row["fps"] == pytest.approx(200.0)


def test_summary_of_unlabelled_frames_has_null_counts_and_ratios() -> None:
    people = PeoplePoseList("m", [PeoplePose((0.0, 0.0, 2.0))])
    rows = [frame_row("r", i, i, "m", people, None, 10.0, None) for i in range(4)]
    row = summarize(to_table(rows, FRAMES_SCHEMA), {}, gate_m=math.inf).to_pylist()[0]
    assert [row[c] for c in (*COUNTS, "accuracy", "hit_rate", "f1", "mean_error_m")] == [None] * 8
    assert (row["frames_scored"], row["frames_run"], row["fps"]) == (0, 4, 100.0)
    assert row["gate_m"] == math.inf


def test_to_table_rejects_a_null_in_a_required_column() -> None:
    row = _row(0)
    row["method"] = None
    with pytest.raises(ValueError, match="column 'method' of table b'frames' must not be null"):
        to_table([row], FRAMES_SCHEMA)


def test_write_table_leaves_nothing_behind_when_writing_fails(tmp_path: Path) -> None:
    target = tmp_path / "summary.parquet"
    target.write_bytes(b"old")
    bad = pa.table({"x": pa.array([(1, 2, 3)], pa.month_day_nano_interval())})
    with pytest.raises(pa.ArrowNotImplementedError):
        write_table(bad, target)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.parquet"]


def test_table_writer_leaves_no_partial_file_after_an_exception(tmp_path: Path) -> None:
    with (
        pytest.raises(RuntimeError, match="detector crashed"),
        TableWriter(tmp_path, "rec", flush_rows=2) as writer,
    ):
        for index in range(5):
            writer.add_frame(_row(index))
        raise RuntimeError("detector crashed")
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_table_writer_flushes_row_groups(tmp_path: Path) -> None:
    with TableWriter(tmp_path, "rec", flush_rows=2) as writer:
        for index in range(5):
            writer.add_frame(_row(index))
    parquet = pq.ParquetFile(tmp_path / "frames" / "rec.parquet")
    assert (parquet.metadata.num_rows, parquet.num_row_groups) == (5, 3)
    assert pq.read_table(tmp_path / "detections" / "rec.parquet").num_rows == 0


def test_read_table_rejects_foreign_and_future_files(tmp_path: Path) -> None:
    plain = tmp_path / "plain.parquet"
    pq.write_table(pa.table({"a": [1]}), plain)
    with pytest.raises(TableError, match=r"plain.parquet: no peoplepose.schema_version"):
        read_table(plain, "summary")
    future = tmp_path / "future.parquet"
    table = SUMMARY_SCHEMA.empty_table()
    pq.write_table(table.replace_schema_metadata({VERSION_KEY: b"99"}), future)
    with pytest.raises(TableError, match="schema version '99', expected '1'"):
        read_table(future, "summary")
    with pytest.raises(FileNotFoundError):
        read_table(tmp_path / "missing.parquet", "summary")
    text = tmp_path / "text.parquet"
    text.write_text("not parquet\n")
    with pytest.raises(TableError, match=r"text.parquet: not a readable Parquet file"):
        read_table(text, "summary")
