"""`peoplepose run` on a recording without labels: counts, agreement, boxes, review, status."""

from __future__ import annotations

import contextlib
import io
import itertools
from pathlib import Path

import cv2
import numpy as np
import polars as pl
import pyarrow as pa
import pytest
from synthlogs import labelled, unlabelled

from peoplepose.cli import main
from peoplepose.methods import colour
from peoplepose.metrics.agreement import confirmations
from peoplepose.metrics.review import review_table
from peoplepose.metrics.tables import DETECTIONS_SCHEMA, FRAMES_SCHEMA, to_table

DETECTORS = "tabletop,ppm,fusion"


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """An unlabelled robot-log-like recording run through the CLI: (DIR, what it printed)."""
    folder = tmp_path_factory.mktemp("unlabelled")
    log = unlabelled(labelled(folder / "lab.mcap"), folder / "robot.mcap")
    out = folder / "out"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        args = ["run", str(log), "--out", str(out), "--quiet", "--jobs", "1"]
        status = main([*args, "--detectors", DETECTORS])
    assert status == 0
    return out, printed.getvalue()


def _line(text: str, name: str) -> list[str]:
    found = [line for line in text.splitlines() if line.startswith(name)]
    assert found, f"no line {name!r} in:\n{text}"
    return found[0][len(name) :].split()


def test_run_prints_people_counts_and_agreement(run: tuple[Path, str]) -> None:
    out, printed = run
    detections = pl.read_parquet(out / "detections" / "robot.parquet")
    frames = pl.read_parquet(out / "frames" / "robot.parquet")
    assert "without labels (1 recording(s))" in printed
    header = printed.split("without labels (1 recording(s)):\n")[1].splitlines()[0].split()
    assert header == ["tabletop", "ppm", "fusion"]
    found = dict(zip(header, map(int, _line(printed, "People found")), strict=True))
    per_method = dict(detections.group_by("method").len().iter_rows())
    assert found == {m: per_method.get(m, 0) for m in header}
    assert found["tabletop"] > 0 and found["fusion"] > 0
    anyone = frames.filter(pl.col("n_detections") > 0).group_by("method").len()
    with_people = dict(zip(header, map(int, _line(printed, "Frames with people")), strict=True))
    assert with_people == {m: dict(anyone.iter_rows()).get(m, 0) for m in header}
    peak = dict(zip(header, _line(printed, "People per frame, max"), strict=True))
    most = dict(frames.group_by("method").agg(pl.col("n_detections").max()).iter_rows())
    assert peak == {m: str(most[m]) for m in header}
    assert "Accuracy %" not in printed  # nothing to score, so no column of dashes
    agreement = pl.read_parquet(out / "agreement.parquet").filter(pl.col("recording") == "ALL")
    share = agreement.filter((pl.col("method") == "ppm") & (pl.col("other") == "tabletop"))
    row = _line(printed.split("agreement %")[1], "ppm")
    assert row[0] == f"{100 * share['share'][0]:.1f}"
    assert row[1] == "·"


def test_agreement_counts_what_another_detector_confirms(run: tuple[Path, str]) -> None:
    out, _ = run
    summary = pl.read_parquet(out / "summary.parquet").filter(pl.col("recording") == "robot")
    fusion = summary.filter(pl.col("method") == "fusion").row(0, named=True)
    detections = pl.read_parquet(out / "detections" / "robot.parquet")
    mine = detections.filter(pl.col("method") == "fusion")
    assert fusion["people"] == mine.height
    assert fusion["mean_confidence"] == pytest.approx(mine["confidence"].mean(), rel=1e-6)
    assert 0 < fusion["confirmed"] <= fusion["people"]
    assert fusion["agreement"] == pytest.approx(fusion["confirmed"] / fusion["people"])
    assert fusion["tp"] is None and fusion["accuracy"] is None


def test_report_shows_the_counts_and_agreement(run: tuple[Path, str]) -> None:
    out, _ = run
    report = (out / "report.md").read_text()
    summary = pl.read_parquet(out / "summary.parquet").filter(pl.col("recording") == "ALL")
    counts = {r["method"]: r["people"] for r in summary.iter_rows(named=True)}
    assert "## Without labels (1 recording(s))" in report
    assert (
        f"| People found | {counts['tabletop']} | {counts['ppm']} | {counts['fusion']} |" in report
    )
    assert "| confirmed by → | tabletop | ppm | fusion |" in report
    assert "All recordings ran." in report
    assert "![robot: people per frame over time](figures/robot_timeline.png)" in report
    assert "![robot: top view of fusion's tracks](figures/robot_tracks.png)" in report
    assert "**Where to look**" in report


def _colour_pixels(png: Path, method: str) -> int:
    image = cv2.imread(str(png))[:, :, ::-1].astype(int)
    hex_colour = colour(method)
    tone = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(image - tone).max(axis=2) <= 12).sum())


def test_overlay_draws_the_boxes_of_a_log_whose_log_times_trail_the_stamps(
    run: tuple[Path, str],
) -> None:
    out, _ = run
    png = out / "figures" / "robot_frames.png"
    # Titles alone give a few dozen pixels of a method's colour; its boxes give thousands.
    assert _colour_pixels(png, "tabletop") > 500
    assert _colour_pixels(png, "fusion") > 500


def test_report_command_rebuilds_the_same_report(run: tuple[Path, str]) -> None:
    out, _ = run
    before = (out / "report.md").read_text()
    (out / "report.md").unlink()
    (out / "figures" / "robot_frames.png").unlink()
    assert main(["report", str(out)]) == 0
    assert (out / "report.md").read_text() == before
    assert _colour_pixels(out / "figures" / "robot_frames.png", "tabletop") > 500


def test_review_table_is_written_and_ranked(run: tuple[Path, str]) -> None:
    out, _ = run
    review = pl.read_parquet(out / "review" / "robot.parquet")
    assert review.height > 0
    assert review["rank"].to_list() == list(range(1, review.height + 1))
    assert review["score"].to_list() == sorted(review["score"].to_list(), reverse=True)
    shown = sorted(review["frame_index"].to_list())
    assert all(b - a >= 5 for a, b in itertools.pairwise(shown))


def _tables(counts: dict[int, dict[str, int]]) -> tuple[pa.Table, pa.Table]:
    frames: list[dict[str, object]] = []
    detections: list[dict[str, object]] = []
    for index, per_method in counts.items():
        for method, n in per_method.items():
            frames.append(
                {
                    "recording": "r",
                    "frame_index": index,
                    "stamp_ns": 1000 * index,
                    "method": method,
                    "n_detections": n,
                    "runtime_ms": 1.0,
                    "available": True,
                    "status": "ok",
                }
            )
            for person in range(n):
                detections.append(
                    {
                        "recording": "r",
                        "frame_index": index,
                        "stamp_ns": 1000 * index,
                        "method": method,
                        "person_index": person,
                        "x": 1.5 * person,
                        "y": 0.0,
                        "z": 3.0,
                        "confidence": 0.9,
                        "bbox_x": 100 + 150 * person,
                        "bbox_y": 50,
                        "bbox_w": 60,
                        "bbox_h": 200,
                        "mask_pixels": 0,
                        "std_dev": 0.0,
                        "track_id": str(person + 1) if method == "fusion" else None,
                        "person_name": "NOREC",
                        "attributes": "{}",
                    }
                )
    return to_table(frames, FRAMES_SCHEMA), to_table(detections, DETECTIONS_SCHEMA)


def test_review_ranks_a_planted_disagreement_first() -> None:
    agreeing = {"tabletop": 1, "hog": 1, "fusion": 1}
    counts = {i: dict(agreeing) for i in range(8)}
    counts[5] = {"tabletop": 1, "hog": 1, "fusion": 3}  # fusion sees two people nobody else does
    counts[2] = {"tabletop": 2, "hog": 1, "fusion": 1}  # a smaller disagreement
    frames, detections = _tables(counts)
    found = confirmations(detections, frames, 0.5)
    review = review_table("r", frames, detections, found.confirmed).to_pylist()
    assert review[0]["frame_index"] == 5 and review[0]["rank"] == 1
    assert review[0]["fusion_people"] == 3 and review[0]["others_people"] == 1
    assert "fusion sees 3, the others 1" in review[0]["reasons"]
    assert review[0]["unconfirmed"] == 2
    assert [r["frame_index"] for r in review] == [5]  # frame 2 is within 5 frames of it
    spaced = review_table("r", frames, detections, found.confirmed, spacing=1).to_pylist()
    assert [r["frame_index"] for r in spaced] == [5, 2]
    assert spaced[1]["score"] < spaced[0]["score"]


def test_a_run_where_every_recording_fails_says_so(tmp_path: Path) -> None:
    bad = tmp_path / "broken.mcap"
    bad.write_bytes(b"\x89MCAP0\r\nnot really")
    out = tmp_path / "out"
    assert main(["run", str(bad), "--out", str(out), "--quiet", "--jobs", "1"]) == 1
    report = (out / "report.md").read_text()
    assert "All recordings ran." not in report
    assert "**1 of 1 recording(s) failed:**" in report
    status = report.split("## ")[0]
    assert "- `broken`: " in status and "broken.mcap" in status
