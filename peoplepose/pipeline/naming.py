"""Names that become topics or file names: derived safely from user and file data."""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def safe_name(text: str) -> str:
    """``text`` reduced to a file-name-safe token (no separators, no leading dots)."""
    cleaned = _UNSAFE.sub("_", text).strip("._") or "unnamed"
    return cleaned.replace("..", "_")


def people_topic(method: str) -> str:
    """The output channel of a method: ``/people/<method>``."""
    return f"/people/{safe_name(method)}"


def recording_stem(path: Path) -> str:
    """The output stem of a recording: its file name without suffix, or its folder name."""
    name = path.name if path.is_dir() else path.stem
    return safe_name(name)


def unique_stems(paths: Iterable[Path]) -> dict[Path, str]:
    """Output stems for many recordings, made unique with ``-2``, ``-3`` where names clash."""
    stems: dict[Path, str] = {}
    used: set[str] = set()
    for path in paths:
        stem = base = recording_stem(path)
        count = 1
        while stem in used:
            count += 1
            stem = f"{base}-{count}"
        used.add(stem)
        stems[path] = stem
    return stems
