"""Small helpers of the hardening tests: a cheap run, file snapshots."""

from __future__ import annotations

import hashlib
from pathlib import Path

from peoplepose.jobs.runner import RunResult, run
from peoplepose.pipeline.settings import RunSettings

CHEAP = RunSettings(detectors=("ppm",))


def cheap_run(paths: list[Path], out: Path) -> RunResult:
    """``run`` with the PPM detector only, in this process, no report."""
    return run(paths, out, CHEAP, jobs=1, backend="sequential", quiet=True, report=False)


def snapshot(root: Path) -> dict[str, str]:
    """Every file under ``root`` (relative path -> sha256)."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }
