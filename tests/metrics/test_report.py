"""The report: built from hand-made tables and a real MCAP, its tables and figures agree."""

from __future__ import annotations

import re
import struct
from pathlib import Path

import polars as pl
import pytest
from matplotlib.figure import Figure

from peoplepose.cli import main
from peoplepose.metrics.report import format_summary, write_report
from peoplepose.metrics.report.figures import save_figure
from peoplepose.metrics.report.snapshots import read_snapshots
from peoplepose.metrics.tables import read_table


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", path
    width, height = struct.unpack(">II", head[16:24])
    return width, height


@pytest.fixture(scope="module")
def report(run_dir: Path) -> str:
    return write_report(run_dir).read_text()


def test_report_has_the_paper_table_with_the_summary_numbers(run_dir: Path, report: str) -> None:
    summary = pl.read_parquet(run_dir / "summary.parquet").filter(pl.col("recording") == "ALL")
    by_method = {r["method"]: r for r in summary.iter_rows(named=True)}
    header = "|  | multimask | face | hog |"
    assert header in report
    m, f, h = by_method["multimask"], by_method["face"], by_method["hog"]
    assert f"| TP | {m['tp']} | {f['tp']} | {h['tp']} |" in report
    assert f"| FN | {m['fn']} | {f['fn']} | {h['fn']} |" in report
    assert f"| Accuracy % | {100 * m['accuracy']:.1f} | {100 * f['accuracy']:.1f} |" in report
    for row in ("TN", "FP", "Hit rate %", "Precision %", "F1 %", "Mean error (m)", "fps"):
        assert report.count(f"| {row} |") == 3  # ALL + the two recordings that ran
    assert "| Paper accuracy % (Table 2) | 90.8 | 22.2 | 8.9 |" in report


def test_report_figures_exist_and_are_pngs(run_dir: Path, report: str) -> None:
    figures = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", report)
    assert "figures/accuracy.png" in figures
    assert {"figures/lab_frames.png", "figures/lab_birdseye.png"} <= set(figures)
    for figure in figures:
        width, height = _png_size(run_dir / figure)
        assert width > 300 and height > 200


def test_report_paragraphs_follow_the_numbers(report: str) -> None:
    assert "**multimask** ran on 4 of 4 frames" in report
    assert "It made no mistake." in report
    assert "**face** ran on 3 of 4 frames" in report
    assert "it could not run on 1" in report
    assert "Most misses (FN 3) on `lab`" in report  # hog misses all three people of lab
    assert "**1 of 3 recording(s) failed:**\n- `broken`: broken.mcap: truncated" in report


def test_snapshots_read_back_the_rgb_and_the_people(run_dir: Path) -> None:
    stamps = [1_000_000_000, 1_200_000_000]
    snaps = read_snapshots(run_dir / "lab.mcap", stamps, {"multimask", "hog"})
    assert [s.stamp_ns for s in snaps] == stamps
    assert all(s.rgb is not None and s.rgb.shape == (480, 640, 3) for s in snaps)
    assert [len(s.people["multimask"]) for s in snaps] == [2, 1]
    assert set(snaps[0].people) == {"multimask", "hog"}
    user = snaps[0].people["multimask"].poses[0].user
    assert user is not None and user.max() == 255


def test_format_summary_prints_the_all_rows(run_dir: Path) -> None:
    text = format_summary(read_table(run_dir / "summary.parquet", "summary"))
    first = text.splitlines()[0].split()
    assert first == ["multimask", "face", "hog"]
    assert "Accuracy %" in text
    assert "not ok: broken" in text


def test_report_command_rebuilds_the_report(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (run_dir / "report.md").unlink(missing_ok=True)
    assert main(["report", str(run_dir)]) == 0
    assert "| TP |" in (run_dir / "report.md").read_text()
    assert "report:" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "nothing")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_save_figure_writes_a_whole_png_or_nothing(tmp_path: Path) -> None:
    figure = Figure(figsize=(2, 2))
    figure.add_subplot().plot([0, 1], [1, 0])
    png = save_figure(figure, tmp_path / "fig" / "a.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="xyz"):
        save_figure(figure, tmp_path / "fig" / "b.xyz")  # matplotlib knows no such format
    assert sorted(p.name for p in (tmp_path / "fig").iterdir()) == ["a.png"]
