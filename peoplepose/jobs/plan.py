"""Split a run into work units: recordings, and time slices of long recordings.

Slicing depends on the recording and ``slice_frames`` alone, never on the number of
workers, so the outputs of a run never depend on ``--jobs``.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from peoplepose.errors import ParameterError, PeopleposeError, StreamError, describe_failure
from peoplepose.io.recording import open_recording
from peoplepose.pipeline.naming import unique_stems
from peoplepose.pipeline.settings import RunSettings

HEAD_TAIL_BYTES = 64 << 10
SLICE_FRAMES = 500


@dataclass(frozen=True)
class Unit:
    """One work unit: a recording, or the frames of it logged in [start_ns, end_ns);
    ``size_bytes`` is its share of the recording's bytes, an estimate of its cost."""

    path: Path
    stem: str
    start_ns: int | None
    end_ns: int | None
    frames: int
    size_bytes: int = 0

    @property
    def key(self) -> str:
        """The unit's name in the manifest."""
        return f"{self.stem}:{self.start_ns}-{self.end_ns}"

    @property
    def tag(self) -> str:
        """The unit's name in its part files."""
        if self.start_ns is None and self.end_ns is None:
            return "all"
        return f"{self.start_ns}-{self.end_ns}"


@dataclass(frozen=True)
class RecordingPlan:
    """A recording, its input fingerprint, and its units (empty if it cannot be opened)."""

    path: Path
    stem: str
    fingerprint: str
    units: tuple[Unit, ...]
    error: str | None = None

    @property
    def frames(self) -> int:
        """The depth frames of the recording."""
        return sum(unit.frames for unit in self.units)


def recording_files(path: Path) -> list[Path]:
    """The file of a recording, or every file of a bag folder, sorted."""
    return sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]


def file_fingerprint(path: Path) -> str:
    """Size, modification time and a hash of the head and tail of every file of a recording."""
    digest = hashlib.sha256()
    for file in recording_files(path):
        stat = file.stat()
        digest.update(f"{file.name}:{stat.st_size}:{stat.st_mtime_ns}".encode())
        with file.open("rb") as handle:
            digest.update(handle.read(HEAD_TAIL_BYTES))
            if stat.st_size > 2 * HEAD_TAIL_BYTES:
                handle.seek(-HEAD_TAIL_BYTES, 2)
                digest.update(handle.read(HEAD_TAIL_BYTES))
    return digest.hexdigest()[:24]


def recording_bytes(path: Path) -> int:
    """The bytes of a recording's file (or of every file of a bag folder)."""
    return sum(file.stat().st_size for file in recording_files(path))


def slice_bounds(first_ns: int, last_ns: int, count: int) -> list[tuple[int | None, int | None]]:
    """``count`` consecutive log-time ranges covering [first_ns, last_ns]."""
    if count <= 1:
        return [(None, None)]
    span = last_ns + 1 - first_ns
    edges = [first_ns + (span * i) // count for i in range(count + 1)]
    return [
        (None if i == 0 else edges[i], None if i == count - 1 else edges[i + 1])
        for i in range(count)
    ]


def slice_count(frames: int, slice_frames: int) -> int:
    """How many slices a recording of ``frames`` frames is cut into."""
    if slice_frames < 1:
        msg = f"slice_frames must be >= 1, got {slice_frames}"
        raise ParameterError(msg)
    return max(1, math.ceil(frames / slice_frames))


def plan_recording(
    path: Path, stem: str, settings: RunSettings, slice_frames: int = SLICE_FRAMES
) -> RecordingPlan:
    """The units of one recording; recordings longer than ``slice_frames`` are time-sliced."""
    try:
        fingerprint = file_fingerprint(path)
        with open_recording(path, **settings.topics(), peek=True) as recording:
            depth = recording.roles.get("depth")
            if depth is None:
                topics = ", ".join(s.topic for s in recording.streams) or "none"
                raise StreamError(path, f"no depth stream (topics: {topics})")
            frames = depth.count
            first_ns, last_ns = depth.first_ns, depth.last_ns
    except (PeopleposeError, OSError) as err:  # the recording is reported; the others go on
        return RecordingPlan(path, stem, "", (), error=describe_failure(err, path))
    count = slice_count(frames, slice_frames)
    bounds = slice_bounds(first_ns, last_ns, count)
    share = frames / len(bounds)
    size = recording_bytes(path)
    counts = [round(share * (i + 1)) - round(share * i) for i in range(len(bounds))]
    units = tuple(
        Unit(path, stem, start, end, n, size * n // max(1, frames))
        for (start, end), n in zip(bounds, counts, strict=True)
    )
    return RecordingPlan(path, stem, fingerprint, units)


def plan_run(
    paths: list[Path], settings: RunSettings, slice_frames: int = SLICE_FRAMES
) -> list[RecordingPlan]:
    """Plans for every recording of a run, with unique output stems."""
    slice_count(0, slice_frames)
    stems = unique_stems(paths)
    return [plan_recording(path, stems[path], settings, slice_frames) for path in paths]
