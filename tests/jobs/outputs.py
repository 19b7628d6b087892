"""Reading a run's outputs back for comparison: MCAP messages and table rows."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
from mcap.reader import make_reader

from peoplepose.commands.verify import verify

KINDS = ("detections", "frames", "truth")


def run_args(inputs: list[Path], out: Path, *extra: str) -> list[str]:
    """``peoplepose run`` arguments of the jobs tests: 2 jobs, quiet, multimask and ppm."""
    return [
        "run",
        *map(str, inputs),
        "--out",
        str(out),
        "--jobs",
        "2",
        "--quiet",
        "--detectors",
        "multimask,ppm",
        *extra,
    ]


def mcap_messages(path: Path) -> list[tuple[str, int, bytes]]:
    """Every message of an MCAP file as (topic, log time, data), in file order."""
    with path.open("rb") as handle:
        return [
            (channel.topic, message.log_time, message.data)
            for _, channel, message in make_reader(handle).iter_messages(log_time_order=True)
        ]


def table_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of a table, without the run-time column that differs between runs."""
    table = pq.read_table(path)
    if "runtime_ms" in table.column_names:
        table = table.drop_columns(["runtime_ms"])
    return table.to_pylist()


def run_outputs(out_dir: Path, stems: list[str]) -> dict[str, Any]:
    """Everything a run wrote for ``stems`` that must not depend on how it ran."""
    found: dict[str, Any] = {}
    for stem in stems:
        found[f"{stem}.mcap"] = mcap_messages(out_dir / f"{stem}.mcap")
        for kind in KINDS:
            found[f"{kind}/{stem}"] = table_rows(out_dir / kind / f"{stem}.parquet")
    return found


def assert_verified(inputs: list[Path], out_dir: Path) -> None:
    """``verify`` finds nothing lost or altered in any output."""
    for path in inputs:
        problems = verify(path, out_dir / f"{path.stem}.mcap")
        assert problems == []


def file_hashes(paths: list[Path]) -> dict[Path, str]:
    """SHA-256 of each file."""
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def leftovers(out_dir: Path) -> list[Path]:
    """Temporary files and part folders left in a run folder."""
    return sorted(p for p in out_dir.rglob("*") if p.name.endswith(".tmp") or ".parts" in p.parts)
