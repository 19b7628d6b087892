"""DIR/matches/<stem>.parquet: a row per detection and per missed person, paired as scored."""

from __future__ import annotations

from pathlib import Path

import polars as pl
import pytest
from synthlogs import labelled

from peoplepose.cli import main

DETECTORS = "tabletop,ppm,fusion"
GATE_M = 0.5


@pytest.fixture(scope="module", params=[500, 7], ids=["whole", "sliced"])
def run_dir(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two labelled recordings run through the CLI, whole or cut into slices of 7 frames."""
    folder = tmp_path_factory.mktemp("matches")
    recordings = [
        labelled(folder / "lab.mcap", "lab", 20, 0),
        labelled(folder / "crowd.mcap", "crowd", 12, 3),
    ]
    out = folder / "out"
    args = ["run", *map(str, recordings), "--out", str(out), "--quiet", "--jobs", "2"]
    assert main([*args, "--detectors", DETECTORS, "--slice-frames", str(request.param)]) == 0
    return out


def test_match_rows_agree_with_the_summary_counts(run_dir: Path) -> None:
    matches = pl.read_parquet(run_dir / "matches" / "*.parquet")
    counts = matches.pivot(
        on="outcome", index=["recording", "method"], values="frame_index", aggregate_function="len"
    ).fill_null(0)
    summary = pl.read_parquet(run_dir / "summary.parquet").filter(pl.col("recording") != "ALL")
    joined = summary.join(counts, on=["recording", "method"], how="left").fill_null(0)
    assert joined.height == 6
    for row in joined.iter_rows(named=True):
        assert (row["TP"], row["FP"], row["FN"]) == (row["tp"], row["fp"], row["fn"]), row
    assert joined["tp"].sum() > 0 and joined["fn"].sum() > 0


def test_every_detection_of_a_scored_frame_has_one_match_row(run_dir: Path) -> None:
    matches = pl.read_parquet(run_dir / "matches" / "*.parquet")
    detections = pl.read_parquet(run_dir / "detections" / "*.parquet")
    key = ["recording", "frame_index", "method", "person_index"]
    found = matches.filter(pl.col("outcome") != "FN").select(key).sort(key)
    assert found.equals(detections.select(key).sort(key))  # synthetic frames all have truth
    assert matches.filter(pl.col("outcome") != "FN").select(key).is_duplicated().sum() == 0


def test_pairs_lie_within_the_gate_and_name_a_true_person(run_dir: Path) -> None:
    matches = pl.read_parquet(run_dir / "matches" / "*.parquet")
    truth = pl.read_parquet(run_dir / "truth" / "*.parquet")
    tp = matches.filter(pl.col("outcome") == "TP")
    assert tp["distance_m"].max() <= GATE_M
    assert tp.filter(pl.col("truth_id").is_null()).height == 0
    fp = matches.filter(pl.col("outcome") == "FP")
    assert fp["truth_id"].null_count() == fp.height and fp["distance_m"].null_count() == fp.height
    paired = tp.join(truth, on=["recording", "frame_index", "truth_id"], how="inner")
    assert paired.height == tp.height
    assert (paired["truth_x"] - paired["x_right"]).abs().max() < 1e-9
    distance = (
        (paired["x"] - paired["truth_x"]) ** 2
        + (paired["y"] - paired["truth_y"]) ** 2
        + (paired["z"] - paired["truth_z"]) ** 2
    ).sqrt()
    assert (distance - paired["distance_m"]).abs().max() < 1e-9
    # no truth person is both paired and missed by one method on one frame
    people = matches.filter(pl.col("outcome") != "FP")
    assert (
        people.select(["recording", "frame_index", "method", "truth_id"]).is_duplicated().sum() == 0
    )


def test_readme_precision_by_distance_band(run_dir: Path) -> None:
    # The README's example, on this run.
    matches = pl.read_parquet(run_dir / "matches" / "*.parquet")
    bands = (
        matches.filter(pl.col("outcome") != "FN")
        .with_columns(z_band_m=pl.col("z").floor().cast(pl.Int32))
        .group_by("method", "z_band_m")
        .agg(detections=pl.len(), precision=(pl.col("outcome") == "TP").mean())
        .sort("method", "z_band_m")
    )
    summary = pl.read_parquet(run_dir / "summary.parquet").filter(pl.col("recording") == "ALL")
    for method in DETECTORS.split(","):
        mine = bands.filter(pl.col("method") == method)
        weighted = (mine["precision"] * mine["detections"]).sum() / mine["detections"].sum()
        expected = summary.filter(pl.col("method") == method)["precision"][0]
        assert weighted == pytest.approx(expected)
