"""The report's text: the paper's table as markdown or plain text, a paragraph per detector."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pyarrow as pa

from peoplepose.metrics.report.cells import count_cell, number_cell, percent_cell
from peoplepose.metrics.report.figures import PAPER_ACCURACY
from peoplepose.metrics.report.unlabelled import (
    agreement_table,
    people_rows,
    people_table,
    unlabelled_recordings,
)
from peoplepose.metrics.tables import ALL, method_key

Row = dict[str, Any]


TABLE_ROWS: list[tuple[str, Any]] = [
    ("TP", lambda r: count_cell(r["tp"])),
    ("TN", lambda r: count_cell(r["tn"])),
    ("FP", lambda r: count_cell(r["fp"])),
    ("FN", lambda r: count_cell(r["fn"])),
    ("Accuracy %", lambda r: percent_cell(r["accuracy"])),
    ("Hit rate %", lambda r: percent_cell(r["hit_rate"])),
    ("Precision %", lambda r: percent_cell(r["precision"])),
    ("Recall %", lambda r: percent_cell(r["recall"])),
    ("F1 %", lambda r: percent_cell(r["f1"])),
    ("Mean error (m)", lambda r: number_cell(r["mean_error_m"], 3)),
    ("fps", lambda r: number_cell(r["fps"], 1)),
    (
        "Frames scored / run / all",
        lambda r: f"{r['frames_scored']} / {r['frames_run']} / {r['frames']}",
    ),
]


TRACKING_ROWS: list[tuple[str, Any]] = [
    ("MOTA %", lambda r: percent_cell(r["mota"])),
    ("MOTP (m)", lambda r: number_cell(r["motp_m"], 3)),
    ("ID switches", lambda r: count_cell(r["id_switches"])),
    ("IDF1 %", lambda r: percent_cell(r["idf1"])),
]


def paper_table(rows: Sequence[Row], paper: bool = False) -> list[list[str]]:
    """The paper's layout: a header of methods, then one line per measure.

    The tracking lines (CLEAR-MOT) follow when any method has tracks.
    """
    ordered = sorted(rows, key=lambda r: method_key(r["method"]))
    lines = [["", *(r["method"] for r in ordered)]]
    lines += [[name, *(cell(r) for r in ordered)] for name, cell in TABLE_ROWS]
    if any(r.get("mota") is not None for r in ordered):
        lines += [[name, *(cell(r) for r in ordered)] for name, cell in TRACKING_ROWS]
    if paper:
        cells = [number_cell(PAPER_ACCURACY.get(r["method"]), 1) for r in ordered]
        lines.append(["Paper accuracy % (Table 2)", *cells])
    return lines


def markdown_table(lines: list[list[str]]) -> str:
    """Lines of cells as a GitHub markdown table."""
    header, *body = lines
    out = ["| " + " | ".join(header) + " |", "|---" + "|---:" * (len(header) - 1) + "|"]
    out += ["| " + " | ".join(cells) + " |" for cells in body]
    return "\n".join(out)


def text_table(lines: list[list[str]]) -> str:
    """Lines of cells as an aligned plain-text table."""
    widths = [max(len(line[i]) for line in lines) for i in range(len(lines[0]))]
    return "\n".join(
        "  ".join(
            cell.ljust(w) if i == 0 else cell.rjust(w)
            for i, (cell, w) in enumerate(zip(line, widths, strict=True))
        )
        for line in lines
    )


def format_summary(summary: pa.Table, agreement: pa.Table | None = None) -> str:
    """The summary for the terminal: the ALL rows in the paper's layout when some frame was
    scored, then the people counts of the recordings without truth and, from ``agreement``,
    how far the detectors agree on them."""
    every = summary.to_pylist()
    rows = [r for r in every if r["recording"] == ALL]
    if not rows:
        return "no detector ran"
    failed = sorted(
        {r["recording"] for r in every if r["recording"] != ALL and r["status"] != "ok"}
    )
    parts = []
    if any(r["frames_scored"] for r in rows):
        parts.append(text_table(paper_table(rows)))
    unlabelled = unlabelled_recordings(every)
    if unlabelled:
        parts.append(
            f"without labels ({len(unlabelled)} recording(s)):\n"
            + text_table(people_table(people_rows(every, unlabelled)))
        )
        if agreement is not None and agreement.num_rows:
            matrix = text_table(agreement_table(agreement, unlabelled))
            parts.append(f"agreement % (row's detections confirmed within the gate):\n{matrix}")
    text = "\n\n".join(parts)
    return text + (f"\nnot ok: {', '.join(failed)}" if failed else "")


def _share(value: float | None) -> str:
    return "n/a" if value is None else f"{100.0 * value:.1f} %"


def narrative(method: str, overall: Row, per_recording: Sequence[Row]) -> str:
    """A short paragraph on one detector from its numbers."""
    parts = [f"**{method}** ran on {overall['frames_run']} of {overall['frames']} frames"]
    if overall["fps"] is not None:
        parts[0] += f" at {overall['fps']:.1f} fps"
    not_run = overall["frames"] - overall["frames_run"]
    if not_run:
        parts.append(f"it could not run on {not_run} (a stream it needs was missing, or it failed)")
    if overall["frames_scored"] == 0:
        parts.append(
            f"no frame had truth, so it is not scored; it found {overall['people']} people on "
            f"{overall['frames_with_people']} frames, {_share(overall['agreement'])} of them "
            "confirmed by another detector"
        )
        return "; ".join(parts) + "."
    people = overall["tp"] + overall["fn"]
    parts.append(
        f"over {overall['frames_scored']} scored frames it found {overall['tp']} of {people} "
        f"people (hit rate {_share(overall['hit_rate'])}) with {overall['fp']} false detection(s) "
        f"(precision {_share(overall['precision'])}), accuracy {_share(overall['accuracy'])}"
    )
    if overall["mean_error_m"] is not None:
        parts[-1] += f", mean 3-D error {overall['mean_error_m']:.2f} m"
    text = "; ".join(parts) + "."
    scored = [r for r in per_recording if r["frames_scored"] > 0 and r["accuracy"] is not None]
    best = max(scored, key=lambda r: r["accuracy"], default=None)
    worst = min(scored, key=lambda r: r["accuracy"], default=None)
    if best is not None and worst is not None and best["accuracy"] > worst["accuracy"]:
        text += (
            f" It worked best on `{best['recording']}` ({_share(best['accuracy'])}) and "
            f"worst on `{worst['recording']}` ({_share(worst['accuracy'])})."
        )
    if overall["fp"] == 0 and overall["fn"] == 0:
        text += " It made no mistake."
    elif len(scored) > 1:
        misses = max(scored, key=lambda r: r["fn"])
        alarms = max(scored, key=lambda r: r["fp"])
        if misses["fn"]:
            text += f" Most misses (FN {misses['fn']}) on `{misses['recording']}`."
        if alarms["fp"]:
            text += f" Most false alarms (FP {alarms['fp']}) on `{alarms['recording']}`."
    precision, recall = overall["precision"] or 0.0, overall["recall"] or 0.0
    if precision >= 0.8 and recall < 0.5:
        text += " It is cautious: what it reports is mostly right, but it misses most people."
    elif recall >= 0.8 and precision < 0.5:
        text += " It is eager: it finds most people but reports many that are not there."
    failures = [r for r in per_recording if r["error"] and r["status"] != "failed"]
    for row in failures[:2]:
        text += f" `{row['recording']}`: {row['status']}, {row['error']}."
    return text
