"""Split a run into work units: recordings, and time slices of long recordings."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from peoplepose.errors import describe_failure
from peoplepose.io.recording import open_recording
from peoplepose.pipeline.naming import unique_stems
from peoplepose.pipeline.settings import RunSettings

HEAD_TAIL_BYTES = 1 << 20


@dataclass(frozen=True)
class Unit:
    """One work unit: a recording, or the frames of it logged in [start_ns, end_ns)."""

    path: Path
    stem: str
    start_ns: int | None
    end_ns: int | None
    frames: int

    @property
    def key(self) -> str:
        """The unit's name in the manifest."""
        return f"{self.stem}:{self.start_ns}-{self.end_ns}"


@dataclass(frozen=True)
class RecordingPlan:
    """A recording, its input fingerprint, and its units (empty if it cannot be opened)."""

    path: Path
    stem: str
    fingerprint: str
    units: tuple[Unit, ...]
    error: str | None = None


def file_fingerprint(path: Path) -> str:
    """Size, modification time and a hash of the head and tail of every file of a recording."""
    digest = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for file in files:
        stat = file.stat()
        digest.update(f"{file.name}:{stat.st_size}:{stat.st_mtime_ns}".encode())
        with file.open("rb") as handle:
            digest.update(handle.read(HEAD_TAIL_BYTES))
            if stat.st_size > 2 * HEAD_TAIL_BYTES:
                handle.seek(-HEAD_TAIL_BYTES, 2)
                digest.update(handle.read(HEAD_TAIL_BYTES))
    return digest.hexdigest()[:24]


def slice_bounds(first_ns: int, last_ns: int, count: int) -> list[tuple[int | None, int | None]]:
    """``count`` consecutive log-time ranges covering [first_ns, last_ns]."""
    if count <= 1:
        return [(None, None)]
    span = last_ns + 1 - first_ns
    edges = [first_ns + (span * i) // count for i in range(count + 1)]
    return [(None if i == 0 else edges[i], None if i == count - 1 else edges[i + 1])
            for i in range(count)]


def plan_recording(path: Path, stem: str, settings: RunSettings, workers: int,
                   slice_frames: int) -> RecordingPlan:
    """The units of one recording; long recordings are cut into time slices."""
    try:
        fingerprint = file_fingerprint(path)
        with open_recording(path, **settings.topics()) as recording:
            depth = recording.roles.get("depth")
            frames = depth.count if depth is not None else 0
            first_ns, last_ns = recording.time_range()
    except Exception as err:
        return RecordingPlan(path, stem, "", (), error=describe_failure(err, path))
    count = 1
    if workers > 1 and frames >= 2 * slice_frames:
        count = min(math.ceil(frames / slice_frames), 4 * workers)
    bounds = slice_bounds(first_ns, last_ns, count)
    share = frames / len(bounds)
    units = tuple(Unit(path, stem, start, end, round(share * (i + 1)) - round(share * i))
                  for i, (start, end) in enumerate(bounds))
    return RecordingPlan(path, stem, fingerprint, units)


def plan_run(paths: list[Path], settings: RunSettings, workers: int,
             slice_frames: int = 500) -> list[RecordingPlan]:
    """Plans for every recording of a run, with unique output stems."""
    stems = unique_stems(paths)
    return [plan_recording(path, stems[path], settings, workers, slice_frames) for path in paths]
